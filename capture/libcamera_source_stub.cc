// The libcamera source of a build without libcamera: it says how to get one.
#include "capture/libcamera_source.h"

namespace pif {

bool LibcameraAvailable() { return false; }

Status OpenLibcameraSource(const LibcameraOptions& options, std::unique_ptr<FrameSource>* out) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("libcamera options: " + why);
  out->reset();
  return Status::DeviceError(
      "this build has no libcamera support: install libcamera-dev and rebuild");
}

}  // namespace pif
