#pragma once
// Sub-pixel, saturation-aware detection of the specular highlight inside one sphere's image disc.
// Values are normalised so that 1 is the sensor's clip level (black subtracted). The highlight is
// the brightest compact blob above the disc's background: its centre comes from a weighted
// log-quadratic (Gaussian) fit when nothing is clipped, from an ellipse fitted to the sub-pixel
// half-level contour of the unclipped rim when the core is clipped, and from the deep inside of
// the clipped core when it is large and that contour is no ellipse (a real flash or lamp:
// hundreds to thousands of saturated pixels with lens streaks and bloom reaching out of it).
// Several candidates are kept so that the tracker can reject a spurious reflection by consistency
// between spheres and frames.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace pif {

// A rectangle of a grey image, row-major, values normalised (1 = clip level).
struct GreyRoi {
  int x0 = 0, y0 = 0;  // top-left pixel in the full image
  int width = 0, height = 0;
  std::vector<float> v;  // width * height values
  // width * height flags, or empty: 1 where the room's reflection clips with the spotlight off (a
  // lamp or a window in a mirror). Those pixels seed no blob, join none and give no contour point,
  // so a highlight that touches such a reflection keeps its own outline.
  std::vector<uint8_t> room;

  float at(int x, int y) const { return v[static_cast<size_t>(y - y0) * width + (x - x0)]; }
  // Whether pixel i (row-major in the rectangle) is the room's reflection.
  bool is_room(size_t i) const { return !room.empty() && room[i]; }
  bool contains(int x, int y) const {
    return x >= x0 && y >= y0 && x < x0 + width && y < y0 + height;
  }
};

// How the centre of a blob is estimated.
enum class HighlightMethod {
  kCentroid,  // background-subtracted intensity-weighted centroid of the blob (the classic tools)
  kFit,       // Gaussian fit (unclipped), rim-contour ellipse fit (clipped core) or the deep
              // inside of a large clipped core whose rim is no ellipse
};

// Options of DetectHighlight.
struct HighlightOptions {
  HighlightMethod method = HighlightMethod::kFit;
  double clip_level = 0.98;    // normalised value at and above which a pixel counts as clipped
  double min_contrast = 0.04;  // normalised: peak minus background needed for a highlight
  double min_snr = 6.0;        // peak minus background in disc noise standard deviations
  int max_blob_px = 600;       // pixels: a larger blob is not a point highlight ...
  double max_blob_disc_fraction = 0.02;  // ... unless under this fraction of the disc's area (a
                                         // large sphere in a real photograph, streaks and bloom)
  double core_depth_px = 3;     // a clipped core whose inscribed radius (pixels) reaches this
  double max_rim_rms_px = 0.5;  // ... and whose rim contour is farther than this RMS (pixels)
                                // from an ellipse (streaks, stars) is centred on its deep inside
  int max_candidates = 3;       // blobs kept per sphere, brightest first
  double disc_margin = 0.96;    // search inside this fraction of the disc radius (limb pixels mix)

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// One highlight candidate.
struct HighlightCandidate {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // sub-pixel centre, full-image pixels
  double peak = 0;                                      // brightest value of the blob (normalised)
  double contrast = 0;                                  // peak minus the disc background
  double snr = 0;                                       // contrast over the disc noise
  int blob_px = 0;                                      // pixels above the half level
  int clipped_px = 0;                                   // pixels at the clip level
  double elongation = 1;        // ratio of the blob's principal second moments (>= 1; motion blur)
  double flux = 0;              // sum of (value - background) over the blob (normalised)
  bool fitted = false;          // true: the sub-pixel fit converged (false: centroid)
  bool from_core = false;       // true: centred on a large clipped core (no contour kept)
  bool touches_border = false;  // the blob reaches the search rectangle's edge (may be cut)
  bool is_static = false;  // set by the tracker: at this pixel in many frames (a room reflection)
  double room_edge_fraction = 0;  // of the blob's outline, the share against room pixels (hidden)
  std::vector<Eigen::Vector2d> contour_px;  // sub-pixel level contour of the blob (full-image px;
                                            // empty for the centroid method and tiny blobs)
};

// Why a disc has no highlight.
enum class HighlightStatus {
  kFound,
  kNoHighlight,   // nothing bright and compact (light behind the sphere, or in shadow)
  kBlobTooLarge,  // the brightest blob is too big (bloom, a window's reflection, the hand)
  kOutOfImage,    // the disc is not inside the image
  kSaturated,     // over half the disc is clipped (overexposed: no highlight can stand out)
};
const char* HighlightStatusName(HighlightStatus s);

// The detection in one disc.
struct HighlightDetection {
  HighlightStatus status = HighlightStatus::kNoHighlight;
  std::vector<HighlightCandidate> candidates;  // brightest first; empty unless kFound
  double background = 0;                       // median of the disc (normalised)
  double noise = 0;  // robust standard deviation of the disc (MAD * 1.4826)
  double peak = 0;   // brightest value in the disc (normalised; below min_contrast: a dark disc)
};

// Searches the disc (centre, radius in full-image pixels) inside `roi` (which should cover it).
// Candidates come brightest first; among clipped ones, the larger clipped core first (a light
// outshines a clipped speck of the room).
HighlightDetection DetectHighlight(const GreyRoi& roi, const Eigen::Vector2d& disc_center_px,
                                   double disc_radius_px, const HighlightOptions& options);

// The centre of a blob by the chosen method (exposed for tests): `seed` is a pixel of the blob,
// `background` the level under it. Returns false if the blob is empty.
bool MeasureBlob(const GreyRoi& roi, const Eigen::Vector2i& seed, double background,
                 const HighlightOptions& options, const std::vector<uint8_t>* allowed,
                 HighlightCandidate* out, std::vector<int>* blob_pixels);

}  // namespace pif
