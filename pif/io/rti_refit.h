#pragma once
// From a dataset's SH maps to the coefficients of the RTI ecosystem (HSH `.rti`, LRGB `.ptm`): our
// model is sampled at a set of directions on the upper hemisphere of the RTI frame, shared by all
// pixels, and each pixel is fitted by least squares, so the pseudo-inverse of the small basis
// matrix is computed once and each pixel is one matrix product.
//
// Value space: RTI files hold 8-bit code values that viewers put on screen as they are (RTIViewer
// shows clamp(Σ c_k H_k, 0, 1) * 255), so the fit is done in sRGB-encoded code values in [0, 1]:
// a linear dataset (unit relative, 1 = the white reference) is scaled by 2^exposure_ev, clamped
// to [0, 1] and sRGB-encoded; an sRGB dataset is clamped (and, with an exposure, decoded, scaled
// and re-encoded). The `.rti` writer records this choice in a '#pif-export' comment line; `.ptm`
// has no place for it.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/io/ptm_file.h"
#include "pif/io/rti_file.h"
#include "pif/util/status.h"

namespace pif {

// RTIViewer's HSH zenith clamp (θ <= π/2 - 0.04, defaultrendering.h): the default fit domain.
constexpr double kRtiViewerMaxZenithRad = 1.5307963267948966;

// Options of the refit to HSH or PTM.
struct RtiRefitOptions {
  int fit_dirs = 300;   // fit directions (Fibonacci spiral over the cap)
  int test_dirs = 101;  // held-out directions of the PSNR (a second, shifted spiral)
  double max_zenith_rad = kRtiViewerMaxZenithRad;  // cap of the fit and test directions (rad)
  double exposure_ev = 0.0;  // gain 2^EV in linear light before the sRGB encoding (EV)
  // Rotation from the dataset's light frame to the RTI frame (x right, y up in the image, z
  // towards the camera); RtiFromLightFrame gives it for a header's frame.
  Eigen::Matrix3d rti_from_light = Eigen::Matrix3d::Identity();
  int threads = 2;  // worker threads over rows (>= 1)

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// rti_from_light for a dataset's light frame: identity for kRtiImage and kTable (the `.lp`
// convention, see LightDirFromLp), diag(1, -1, -1) for the OpenCV camera frame.
Eigen::Matrix3d RtiFromLightFrame(PifLightFrame frame);

// `count` unit directions on a Fibonacci spiral over the cap θ <= max_zenith_rad (equal-area
// rings), the spiral turned by phase_rad about z.
std::vector<Eigen::Vector3d> RtiCapDirections(int count, double max_zenith_rad, double phase_rad);

// The fit directions and the held-out test directions of `options` (RTI frame, disjoint).
std::vector<Eigen::Vector3d> RtiFitDirections(const RtiRefitOptions& options);
std::vector<Eigen::Vector3d> RtiTestDirections(const RtiRefitOptions& options);

// A model's displayed code values at fixed directions: values (directions x 3) of pixel
// y * width + x. Callers keep the model alive while the sampler is used.
using PixelCodeSampler = std::function<void(int64_t pixel, Eigen::MatrixXd* values)>;

// Our dataset in code values (see the header comment). Grey maps give R = G = B; maps of 3 or more
// channels use the first three. dirs_rti: RTI frame.
PixelCodeSampler ShCodeSampler(const ShMaps& maps, PifColourSpace space,
                               const std::vector<Eigen::Vector3d>& dirs_rti,
                               const Eigen::Matrix3d& rti_from_light, double exposure_ev);
// An HSH image and an LRGB PTM as a viewer shows them (clamped to [0, 1]).
PixelCodeSampler HshCodeSampler(const RtiHshImage& image,
                                const std::vector<Eigen::Vector3d>& dirs_rti);
PixelCodeSampler PtmCodeSampler(const PtmLrgbImage& image,
                                const std::vector<Eigen::Vector3d>& dirs_rti);

// PSNR (dB, peak 1) between two samplers over `pixels` pixels, all directions and channels.
double CodePsnrDb(const PixelCodeSampler& reference, const PixelCodeSampler& test, int64_t pixels,
                  int threads);

// Refits maps to `terms` (4, 9 or 16) HSH terms per channel. Fails (kInvalidInput) for bad
// options, empty maps or 2 colour channels.
Status RefitHsh(const ShMaps& maps, PifColourSpace space, int terms, const RtiRefitOptions& options,
                RtiHshImage* out);

// Refits maps to an LRGB PTM: per pixel the chroma is the least-squares factor of the three
// channels' samples against their mean (normalised to a largest component of 1, then quantised
// to bytes), and L (255 = gain 1) is the polynomial fit of the samples projected on that chroma.
Status RefitPtm(const ShMaps& maps, PifColourSpace space, const RtiRefitOptions& options,
                PtmLrgbImage* out);

// PSNR (dB) of the file as written (quantised to bytes, then decoded) against our model at the
// held-out directions of `options`.
double HshRefitPsnrDb(const ShMaps& maps, PifColourSpace space, const RtiHshImage& image,
                      const RtiRefitOptions& options);
double PtmRefitPsnrDb(const ShMaps& maps, PifColourSpace space, const PtmLrgbImage& image,
                      const RtiRefitOptions& options);

// The '#pif-export ...' comment line (without '#') recording the value space of an export.
std::string RtiExportComment(PifColourSpace space, const RtiRefitOptions& options);

}  // namespace pif
