#pragma once
// Radiometry of the camera: the response (pixel code -> linear exposure), the black level from
// dark frames, and the light-intensity reference read off a matte sphere.

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "pif/util/status.h"

namespace pif {

// How pixel codes map to linear exposure.
enum class ResponseKind {
  kLinear,      // RAW or a linear sensor: exposure = code
  kSrgb,        // the sRGB transfer function (IEC 61966-2-1)
  kGamma,       // exposure = code^gamma
  kTable,       // measured, one value per 8-bit code and channel (Debevec/Robertson)
  kPolynomial,  // measured, exposure = sum_k a_k code^k, k = 1..degree, per channel (Ceres fit)
};
const char* ResponseKindName(ResponseKind k);
bool ParseResponseKind(const std::string& name, ResponseKind* k);

// The camera response. Codes are normalised to [0, 1] (code / max code); exposure is linear with
// exposure(1) = 1 (up to the black level).
struct Response {
  ResponseKind kind = ResponseKind::kLinear;
  double gamma = 2.2;                      // kGamma exponent
  std::vector<std::vector<double>> table;  // kTable: [channel][code], 256 codes
  std::vector<std::vector<double>> poly;   // kPolynomial: [channel][k-1] coefficient of code^k
  std::vector<double> black_level;         // per channel, normalised code units (empty: 0)
  std::vector<double> black_level_std;     // per channel, temporal noise of the dark frames
  double saturation = 0.98;                // normalised codes above this are clipped, untrusted
  double fit_rms = 0;                      // RMS of the measured fit (relative exposure units)

  // The linear exposure of a normalised code of channel c (black level subtracted first).
  double ToLinear(double code, int channel = 0) const;
};

// Options of the bracket fit.
struct ResponseFitOptions {
  int degree = 5;          // polynomial degree of the Ceres fit
  int samples = 2000;      // pixels sampled from the bracket
  double min_code = 0.02;  // codes below are too noisy, normalised
  double max_code = 0.97;  // codes above may be clipped, normalised
  uint64_t seed = 1;       // pixel sampling seed

  bool Check(std::string* why) const;
};

// Measures the response from an exposure bracket of a static scene: `images` all of one size and
// type (CV_8UC1/3 -> OpenCV Debevec into a table; CV_16UC1/3 or CV_32F in [0,1] -> a Ceres fit of
// the Mitsunaga–Nayar polynomial on ratios of consecutive exposures, Cauchy loss), `exposure_s`
// the exposure time of each. InvalidInput for fewer than 2 images, unequal sizes, equal times.
Status CalibrateResponse(const std::vector<cv::Mat>& images, const std::vector<double>& exposure_s,
                         const ResponseFitOptions& options, Response* response);

// Black level per channel (normalised codes) and its temporal noise from dark frames (lens
// capped). InvalidInput if the frames differ in size or are not dark (mean above 0.25).
Status BlackLevelFromDarkFrames(const std::vector<cv::Mat>& frames, Response* response);

// The light intensity reference from a matte (Lambertian) sphere lit by a point light: over the
// sphere's visible pixels facing the light, the median of value * d^2 / cos(incidence), with d the
// distance from the surface point to the light. `linear` is one channel, CV_32F, linear exposure.
// Its ratio between frames is the ratio of the light's intensity times the albedo. Pixels that are
// not finite (a caller's mark for clipped) are skipped. Returns 0 when fewer than 20 pixels face
// the light.
double MatteLightIntensity(const cv::Mat& linear, const Camera& camera,
                           const Eigen::Vector3d& center_in_cam, double radius,
                           const Eigen::Vector3d& light_pos_in_cam);

}  // namespace pif
