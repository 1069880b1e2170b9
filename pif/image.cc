#include "pif/image.h"

#include <string>

namespace pif {

PlanarImage::PlanarImage(int width, int height, int planes, float fill)
    : width_(width), height_(height), planes_(planes) {
  if (width < 0 || height < 0 || planes < 0) {
    throw std::invalid_argument("PlanarImage: negative size " + std::to_string(width) + "x" +
                                std::to_string(height) + "x" + std::to_string(planes));
  }
  data_.assign(static_cast<size_t>(width) * height * planes, fill);
}

ShMaps::ShMaps(int width, int height, int channels_in, int lmax_in)
    : lmax(lmax_in), channels(channels_in) {
  if (lmax_in < 0 || channels_in < 0)
    throw std::invalid_argument("ShMaps: negative lmax or channels");
  coeffs = PlanarImage(width, height, channels_in * ShCount(lmax_in));
}

}  // namespace pif
