// Registers every file format the tools read as fields: OpenVDB grids for volume("x.vdb")
// (field/vdb_dataset.h) and PNG/EXR images for image(...) and images(...)
// (field/image_volume.h, decoded by the renderer's image reader). Call once at start-up;
// idempotent.
#pragma once

namespace field {

void registerFileFormats();

}  // namespace field
