#include "pif/util/random.h"

#include <numbers>

namespace pif {

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

int64_t Rng::Poisson(double lambda) {
  if (!(lambda > 0.0)) return 0;
  if (lambda > 64.0) {
    const double x = std::round(Normal(lambda, std::sqrt(lambda)));
    return x < 0.0 ? 0 : static_cast<int64_t>(x);
  }
  const double limit = std::exp(-lambda);
  double p = Uniform();
  int64_t k = 0;
  while (p > limit) {
    p *= Uniform();
    ++k;
  }
  return k;
}

}  // namespace pif
