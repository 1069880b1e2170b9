#pragma once
// The procedural benchmark scene of `pif bench codec` (until the synthetic camera is available): a
// 1024x256 tabletop relief seen from above under directional lights on the upper hemisphere, with
// an albedo texture, a normal map, a box casting shadows, and glossy regions (Blinn-Phong).
// Radiance is sampled under the capture lights and fitted per pixel by least squares in the SH
// basis (pif/sh.h), giving the "uncompressed" SH maps the codec is measured against.

#include <Eigen/Core>
#include <vector>

#include "pif/image.h"

namespace pif {

// Geometry and sampling of the scene.
struct CodecSceneOptions {
  int width = 1024;      // px
  int height = 256;      // px
  int lmax = 4;          // SH band of the fit
  int lights = 300;      // capture light directions (Fibonacci, polar angle <= max_theta_deg)
  int test_lights = 40;  // held-out light directions for PSNR (random, same domain)
  double max_theta_deg = 80.0;  // lowest light: 10 degrees above the table
  uint64_t seed = 7;            // texture and held-out lights
  bool glossy = true;           // false: no specular regions (a matte scene, shadows kept)
  int threads = 2;              // worker threads
};

// The scene's SH maps and light sets; directions in the table frame (z up, camera at +z).
struct CodecScene {
  ShMaps maps;                                // RGB, fitted by least squares
  std::vector<Eigen::Vector3d> capture_dirs;  // the lights the radiance was sampled under
  std::vector<Eigen::Vector3d> test_dirs;     // held-out lights
  std::vector<Eigen::Vector3f> palette;       // albedo of the scene's tiles (seeded)
  double fit_rms = 0.0;  // RMS residual of the fit at the capture lights (radiance, peak ~1)
};

// `count` directions on a Fibonacci spiral over the cap of polar angle <= max_theta (radians).
std::vector<Eigen::Vector3d> FibonacciCap(int count, double max_theta);

// Renders and fits the scene (seconds on two cores at the default size).
CodecScene MakeCodecScene(const CodecSceneOptions& options);

// The scene's lights and palette only (no maps): what MakeCodecScene fits, for benches that fit
// the rendered samples their own way.
CodecScene MakeCodecSceneLights(const CodecSceneOptions& options);

// Radiance of row y under each light (table frame): f is lights x (3 width), column 3 x + c.
void RenderCodecSceneRow(const CodecSceneOptions& options, const CodecScene& scene, int y,
                         const std::vector<Eigen::Vector3d>& lights, Eigen::MatrixXf* f);

// Sum of every float of the maps on `threads` threads: one pass over them, the time a decoder's
// output takes to read (the unit of `pif bench codec`'s decode_over_pass).
double SumOfMaps(const ShMaps& maps, int threads);

}  // namespace pif
