// What every volume-file reader (NRRD, raw, MetaImage, VTK ImageData, DICOM) shares,
// private to libfield: reading a whole regular file, the size limits checked before
// anything is allocated, zlib inflation bounded by the expected size, decoding samples
// of any stored type to floats, finite numbers from header text, and the one world
// frame (LPS) that anatomical sources are converted to. Errors are VolumeFileErrors
// naming the file.
#pragma once
#include "field/dense_volume.h"
#include "field/volume_file.h"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace field::volumeio {

[[noreturn]] void fail(const std::string& path, const std::string& what);

std::string lower(std::string s);
std::string trim(const std::string& s);
// "103x94x161"
std::string dims3(const std::array<int, 3>& d);

// Bytes per sample of a canonical type (canonicalSampleType); 0 when unknown.
size_t typeSize(const std::string& type);
// "int8, uint8, int16, uint16, int32, uint32, int64, uint64, float or double"
const char* supportedTypesText();

// The file's bytes; refuses a missing file, a directory, a FIFO or a device.
std::string readAll(const std::string& path);

// The largest volume any reader accepts (samples), checked before allocating.
constexpr size_t kMaxSamples = size_t(1) << 32;
// nx*ny*nz after checking each is in 1..2^20 and the product is at most kMaxSamples.
size_t sampleCount(const std::string& path, const std::array<long long, 3>& dims);

// zlib or gzip data inflated to exactly `expected` bytes: a stream that does not
// inflate, ends early or holds more is an error. Data too short to hold `expected`
// bytes at zlib's best ratio is refused before anything is allocated. Messages say
// "corrupt <kind> data", "truncated <kind> data" ("gzip", "compressed") and end in what.
std::string inflateExactly(const std::string& path, const unsigned char* src, size_t n,
                           size_t expected, const std::string& what,
                           const std::string& kind = "compressed");

// count samples of `type` at p (count * typeSize(type) bytes), as floats; a non-finite
// sample is an error naming its index.
std::vector<float> decodeSamples(const std::string& path, const unsigned char* p, size_t count,
                                 const std::string& type, bool bigEndian);
bool hostBigEndian();

// One finite number (strtod syntax, the whole of `text` but surrounding blanks);
// false when `text` is not one.
bool parseFinite(const std::string& text, double& out);
// Exactly n finite numbers separated by blanks (or commas) from `text`; errors name
// the key: "'ElementSpacing': expected 3 finite numbers, found 'nan 1 1'".
std::vector<double> parseNumbers(const std::string& path, const std::string& key,
                                 const std::string& text, size_t n);

// Refuses index axes that are singular (a zero spacing, parallel directions):
// "<what> gives singular sample axes".
void checkAxes(const std::string& path, const VolumeGeometry& g, const std::string& what);

// Anatomical frames of a source's coordinates, converted to the one world frame LPS
// (x towards the patient's left, y posterior, z superior): RAS negates x and y, LAS y.
enum class Frame { LPS, RAS, LAS, AsIs };
void toLps(VolumeGeometry& g, Frame f);

}  // namespace field::volumeio
