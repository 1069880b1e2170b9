#pragma once
// Relighting with directional lights (eq. 2 of Wong et al., the linearity of light): every light
// folds into one basis vector per channel, y_c = Σ_i I_ic σ_l Y(L_i), then each pixel is one dot
// product per channel with its coefficients, clamped at 0. The kernel streams the planar maps in
// L1-sized tiles, so it runs near the memory-bandwidth limit (sh-numerics.md §5).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"

namespace pif {

// A distant light: unit direction towards the light in the light frame, and RGB intensity
// (scale factors of the radiance the maps were fitted to; any value >= 0, HDR allowed).
struct DirectionalLight {
  Eigen::Vector3d dir_in_light = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d rgb = Eigen::Vector3d::Ones();
};

// Ringing window applied per band l (Sloan, "Stupid SH tricks"); for shadow-dominated content.
enum class ShWindow {
  kNone,     // σ_l = 1
  kHanning,  // σ_l = (1 + cos(π l / (lmax + 1))) / 2
  kLanczos,  // σ_l = sinc(l / (lmax + 1))
};

// Options of the relighter.
struct RelightOptions {
  ShWindow window = ShWindow::kNone;  // ringing window
  bool clamp_negative = true;         // clamp relit radiance at 0
  int threads = 1;                    // worker threads over rows (>= 1)

  // False, with the violated rule in *why, if an option is out of range.
  bool Check(std::string* why) const;
};

// σ_0 .. σ_lmax of a window.
std::vector<double> ShWindowFactors(ShWindow window, int lmax);

// Folds lights into light vectors in the maps' basis: row c (channels rows, ShCount(lmax) columns)
// is y_c. A 1-channel map uses the mean of each light's RGB. Throws std::invalid_argument for a
// non-finite or zero direction or a negative/non-finite intensity.
Eigen::MatrixXf FoldLights(const std::vector<DirectionalLight>& lights, int lmax, int channels,
                           ShBasisKind basis, ShWindow window = ShWindow::kNone);

// out(x, y, c) = Σ_k light_vectors(c, k) maps.map(c, k)(x, y), clamped at 0 if asked. `out` is
// (re)allocated to the maps' size with maps.channels planes. Throws std::invalid_argument on a
// shape mismatch or bad options.
void Relight(const ShMaps& maps, const Eigen::MatrixXf& light_vectors,
             const RelightOptions& options, PlanarImage* out);

// FoldLights + Relight.
PlanarImage RelightDirectional(const ShMaps& maps, const std::vector<DirectionalLight>& lights,
                               const RelightOptions& options = {});

// Slow reference: per pixel, per light, EvalShReference and a double dot product.
PlanarImage RelightReference(const ShMaps& maps, const std::vector<DirectionalLight>& lights,
                             const RelightOptions& options = {});

// Reads every coefficient float of the maps once (sum of all values) on `threads` threads: the
// streaming limit that relighting is measured against.
double StreamMaps(const ShMaps& maps, int threads);

}  // namespace pif
