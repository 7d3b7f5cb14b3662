// Images and image sequences as discrete fields (the paper's Figure 3: a photo on a board,
// a video of fire): an image becomes a thin slab, a sequence a volume with time along z.
//
// Decoding PNG/EXR is not libfield's job: a tool registers an ImageReader at start-up
// (field/file_formats.h does, with the renderer's PNG/EXR reader). Colours are linear
// and straight (not premultiplied).
#pragma once
#include "field/dense_volume.h"

#include <functional>
#include <string>
#include <vector>

namespace field {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<float> rgba;  // straight linear RGBA, row-major from the top row
};

using ImageReader = std::function<RgbaImage(const std::string& path)>;
void setImageReader(ImageReader reader);
// Throws VolumeFileError when no reader is registered or the file cannot be read.
RgbaImage readImageFile(const std::string& path);

enum class ImageChannel { Red, Green, Blue, Alpha, Luminance };
// "r"/"red", "g"/"green", "b"/"blue", "a"/"alpha", "luminance"/"l"; false if unknown.
bool parseImageChannel(const std::string& s, ImageChannel& out);

// One channel of the frames as volume samples. The image covers x in [-w/2, w/2]
// (columns, left to right) and y in [-h/2, h/2] (rows, top = +h/2), sample centres at
// the pixel centres. One frame: two identical layers at z = -depth/2 and +depth/2, so the
// value is constant through the slab and fades to 0 over `depth` beyond it. Several
// frames (all the same size, else an error naming the frame): frame f at
// z = -depth/2 + f * depth/(count-1).
VolumeData imageVolume(const std::vector<RgbaImage>& frames, const std::vector<std::string>& paths,
                       ImageChannel channel, double width, double height, double depth);

}  // namespace field
