#pragma once
// Relighting with lights at a finite distance (point, spot, slide projector) and with an
// environment (the paper's eq. 2 with a per-pixel light: each pixel's 3-D point x sees the light at
// p from its own direction d = (p - x) / |p - x|, with its own 1/r^2 and emission factor):
//   out_c(x) = Σ_lights  e_c(light, x) (r0 / |p - x|)^2  Σ_k Y_k(d) c_ck(x),
// where e_c is the light's colour times its cone (spot) or slide (projector) value towards x, and
// r0 is the dataset's unit distance (a light of colour 1 at r0 lights like a unit directional
// light). The kernel evaluates the SH basis for a tile of pixels at once (an SoA recurrence the
// compiler vectorises) and streams the coefficient planes, as Relight does; maps must be in the
// plain SH basis (ToShBasis converts once per dataset). Maps must hold linear radiance (a model of
// sRGB code values does not add up over pixels' own directions). An environment folds into one
// light vector (FoldEnvironment) and costs one directional relight.
//
// Projector slide coordinates: right = axis x up_hint, up = right x axis, with up_hint = +z of the
// light frame (+y when the axis is within 8 deg of vertical); a direction v from the projector
// (v.axis > 0) meets the slide at (v.right, v.up) / v.axis, spanning tan(fov_x / 2) across half the
// slide's width and tan(fov_x / 2) * height / width across half its height; row 0 is the top.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pif/image.h"
#include "pif/relight.h"

namespace pif {

// Each pixel's 3-D point in the maps' light frame, metres (row-major, width*height, one plane per
// coordinate so the kernel reads them as vectors), and whether it is known (0: left dark).
struct PixelPoints {
  int width = 0, height = 0;
  std::vector<float> x_m, y_m, z_m;  // in the light frame
  std::vector<uint8_t> valid;        // 1 = point known, 0 = unknown (no other value)

  // Sizes for w x h pixels, every point unknown.
  void Resize(int w, int h) {
    width = w, height = h;
    const size_t n = static_cast<size_t>(w) * h;
    x_m.assign(n, 0.0f), y_m.assign(n, 0.0f), z_m.assign(n, 0.0f), valid.assign(n, 0);
  }
  // Sets pixel i's point (known).
  void Set(size_t i, const Eigen::Vector3d& p) {
    x_m[i] = static_cast<float>(p.x()), y_m[i] = static_cast<float>(p.y());
    z_m[i] = static_cast<float>(p.z()), valid[i] = 1;
  }
  // Pixel i's point.
  Eigen::Vector3d Point(size_t i) const { return Eigen::Vector3d(x_m[i], y_m[i], z_m[i]); }
};

// What a local light emits towards a direction.
enum class LocalLightKind {
  kPoint,      // isotropic
  kSpot,       // smooth cone about its axis (the synthetic rig's profile)
  kProjector,  // a slide through a pinhole: colour of the slide pixel the ray passes
};

// A light at a finite distance, in the maps' light frame.
struct LocalLight {
  LocalLightKind kind = LocalLightKind::kPoint;
  Eigen::Vector3d position_m = Eigen::Vector3d::UnitZ();  // emitter position, metres
  Eigen::Vector3d rgb = Eigen::Vector3d::Ones();          // colour (>= 0), relative units
  Eigen::Vector3d axis = -Eigen::Vector3d::UnitZ();       // spot/projector: where it points
  double cone_outer_deg = 30;          // spot: zero beyond this half angle from the axis
  double cone_inner_deg = 25;          // spot: full intensity within this half angle
  double fov_x_deg = 40;               // projector: full horizontal field of view of the slide
  const PlanarImage* slide = nullptr;  // projector: linear RGB (3 planes), row 0 at the top

  // False with the violated rule in *why (non-finite values, a zero axis, cone angles out of
  // 0 < inner < outer < 180, a projector without a 3-plane slide or a fov outside (0, 170)).
  bool Check(std::string* why) const;
};

// Options of the local relighter.
struct LocalRelightOptions {
  double unit_distance_m = 1.0;  // r0: the distance at which colour 1 equals a unit directional
  int threads = 1;               // worker threads over pixel ranges (>= 1)
};

// Maps in the plain SH basis (c_sh = T u, T = ShFromBasis); a copy when already there.
ShMaps ToShBasis(const ShMaps& maps, int threads = 1);

// Emission factor of a light towards unit direction `dir_from_light` (from the light to the
// point): rgb times the cone or slide value; zero outside a spot's cone or a projector's slide.
Eigen::Vector3d LocalEmission(const LocalLight& light, const Eigen::Vector3d& dir_from_light);

// Adds every light's contribution into `out` (allocated, zeroed, when its size differs from the
// maps'). `maps` must be in ShBasisKind::kSh (throws std::invalid_argument otherwise, or on a
// points/maps size mismatch or a bad light). Not clamped: call ClampNegative after the last light.
void RelightLocal(const ShMaps& maps, const PixelPoints& points,
                  const std::vector<LocalLight>& lights, const LocalRelightOptions& options,
                  PlanarImage* out);

// Slow reference of RelightLocal: per pixel and light, LocalEmission and EvalShReference in
// double, any basis (converted per pixel with ShFromBasis).
PlanarImage RelightLocalReference(const ShMaps& maps, const PixelPoints& points,
                                  const std::vector<LocalLight>& lights,
                                  const LocalRelightOptions& options);

// Sets every negative value of `image` to 0.
void ClampNegative(PlanarImage* image);

// An equirectangular environment (linear RGB radiance, row 0 at +z of the light frame, column u at
// azimuth φ = 2π (u + 0.5) / width from +x towards +y) folded into light vectors in `basis`:
// y_ck = Σ_px L_c(ω) Y_k(ω) dω over the upper hemisphere z > 0 only (the dataset knows nothing
// below its table), windowed like FoldLights. Rows: channels; 1 channel takes the mean of RGB.
// Throws std::invalid_argument for an empty map or one without 3 planes.
Eigen::MatrixXf FoldEnvironment(const PlanarImage& equirect, int lmax, int channels,
                                ShBasisKind basis, ShWindow window = ShWindow::kNone);

}  // namespace pif
