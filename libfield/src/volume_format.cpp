// readVolume: which reader a path goes to (volume_file.h). By extension, case-blind;
// a directory is a DICOM series.
#include "field/volume_file.h"

#include "volume_bytes.h"

#include <filesystem>

namespace field {

namespace {

enum class Format { None, Nrrd, MetaImage, Vti, Dicom };

Format formatOf(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Format::Dicom;
  const std::string ext = volumeio::lower(std::filesystem::path(path).extension().string());
  if (ext == ".nrrd" || ext == ".nhdr") return Format::Nrrd;
  if (ext == ".mha" || ext == ".mhd") return Format::MetaImage;
  if (ext == ".vti") return Format::Vti;
  if (ext == ".dcm" || ext == ".dicom") return Format::Dicom;
  return Format::None;
}

}  // namespace

bool isVolumePath(const std::string& path) { return formatOf(path) != Format::None; }

std::string volumeFormatsText() {
  return "NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd), VTK ImageData (.vti), DICOM (a folder "
         "holding one series, or a .dcm file)";
}

VolumeData readVolume(const std::string& path) {
  switch (formatOf(path)) {
    case Format::Nrrd: return readNrrd(path);
    case Format::MetaImage: return readMetaImage(path);
    case Format::Vti: return readVtkImageData(path);
    case Format::Dicom: return readDicom(path);
    case Format::None: break;
  }
  volumeio::fail(path, "not a volume file this reader knows (" + volumeFormatsText() +
                           "; a raw file needs its layout)");
}

}  // namespace field
