#include "field/dataset_loader.h"

#include <cctype>
#include <filesystem>
#include <map>
#include <mutex>

namespace field {

namespace {

std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, DatasetLoader>& registry() {
  static std::map<std::string, DatasetLoader> r;
  return r;
}

}  // namespace

void registerDatasetLoader(const std::string& extension, DatasetLoader loader) {
  std::lock_guard<std::mutex> lock(registryMutex());
  registry()[extension] = std::move(loader);
}

std::vector<DatasetPtr> loadDataset(const std::string& path, const DatasetOptions& o) {
  if (o.raw) return {std::make_shared<DenseVolume>(readRaw(path, o.layout), o.interp, o.outside)};
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".vti")  // `grid` names the PointData array
    return {std::make_shared<DenseVolume>(readVtkImageData(path, o.grid), o.interp, o.outside)};
  if (isVolumePath(path)) return {std::make_shared<DenseVolume>(readVolume(path), o.interp, o.outside)};
  DatasetLoader loader;
  std::string known = volumeFormatsText() + ", raw files (with dims = ..., type = ...)";
  {
    std::lock_guard<std::mutex> lock(registryMutex());
    auto it = registry().find(ext);
    if (it != registry().end()) loader = it->second;
    for (const auto& kv : registry()) known += ", " + kv.first;
  }
  if (!loader)
    throw VolumeFileError(path + ": unsupported volume format '" + ext + "' (supported: " + known + ")");
  return loader(path, o);
}

}  // namespace field
