#include "pif/image.h"

#include "pif/util/huge_pages.h"

#include <string>

namespace pif {

PlanarImage::PlanarImage(int width, int height, int planes, float fill)
    : width_(width), height_(height), planes_(planes) {
  if (width < 0 || height < 0 || planes < 0) {
    throw std::invalid_argument("PlanarImage: negative size " + std::to_string(width) + "x" +
                                std::to_string(height) + "x" + std::to_string(planes));
  }
  const size_t n = static_cast<size_t>(width) * height * planes;
  data_.reserve(n);  // allocated, not yet touched: huge pages can still be asked for
  AdviseHugePages(data_.data(), n * sizeof(float));
  data_.assign(n, fill);
}

ShMaps::ShMaps(int width, int height, int channels_in, int lmax_in)
    : lmax(lmax_in), channels(channels_in) {
  if (lmax_in < 0 || channels_in < 0)
    throw std::invalid_argument("ShMaps: negative lmax or channels");
  coeffs = PlanarImage(width, height, channels_in * ShCount(lmax_in));
}

}  // namespace pif
