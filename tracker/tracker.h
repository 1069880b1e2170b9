#pragma once
// The per-frame light tracker: finds the highlight on every highlight sphere (in a window predicted
// from the last frames when it can), rejects spurious reflections by consistency between spheres
// and with the previous frames, marks occluded spheres, solves the light (tracker/light_solver.h)
// and accepts or rejects the frame with a reason.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "pif/io/frame_source.h"
#include "tracker/highlight.h"
#include "tracker/light_solver.h"

namespace pif {

// A sphere the tracker reads highlights from.
struct TrackerSphere {
  std::string name;
  MirrorSphere sphere;  // camera frame, metres (orthographic camera: centre z = 0, x/y metres)
};

// What the tracker knows about the rig: the camera and the highlight spheres.
struct TrackerSetup {
  Camera camera;
  std::vector<TrackerSphere> spheres;
};

// How frames relate to each other.
enum class TrackMode {
  kSequence,  // frames of one capture in time order (video, a live session): the highlight is
              // predicted from the last frames, a sphere's reference image marks occlusion, static
              // room reflections are learnt, and a lone sphere's jump rejects the frame
  kStills,    // independent photographs (a folder of stills, a handheld flash): every image is
              // judged on its own, with no state carried from one image to the next
};
// "sequence" or "stills".
const char* TrackModeName(TrackMode m);

// Options of the tracker. Pixel values are normalised: (value - black) / (max - black).
struct TrackerOptions {
  TrackMode mode = TrackMode::kSequence;
  HighlightOptions highlight;
  LightSolveOptions solve;
  double black_level = 0;             // normalised code of black (0..1 of the full range)
  bool fit_on_sphere = true;          // fit method: centre from the cap on the sphere (no
                                      // foreshortening bias; tracker/highlight_cap.h)
  double highlight_sigma_px = 0.15;   // highlight standard deviation given to the solver, pixels
  double max_residual_px = 2.5;       // a highlight farther from the joint solution is spurious
  double max_normal_deg = 78;         // highlights closer to the limb are not used, degrees
  bool temporal = true;               // sequence mode: predict the highlight from the last frames
  double window_px = 20;              // half size of the predicted search window, pixels
  double max_jump_deg = 20;           // direction change from the previous frame that rejects
  double occlusion_delta = 0.08;      // normalised change from the sphere's reference image
  double occlusion_fraction = 0.2;    // fraction of changed disc pixels that marks occlusion
  double blur_elongation = 2.5;       // highlight elongation above which a frame is flagged blurred
  double max_dir_std_deg = 2.0;       // frames with a larger direction uncertainty are rejected
  double max_rival_flux_ratio = 0.5;  // stills seen by one sphere: a second highlight with this
                                      // fraction of the chosen one's flux rejects the image
  double room_level = 0.9;  // SetRoomImage: a pixel this bright with the spotlight off (near
                            // the clip level: nothing can be read on top of it) is masked, and
                            // dimmer room light is subtracted from the frame instead ...
  int room_grow_px = 0;     // ... and the mask grown by this many pixels (their light is already
                            // subtracted: a 1 px growth hid part of 66 of 120 chrome highlights
                            // on `pif bench pipeline` and cost 0.25 dB)

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// What became of one sphere in one frame.
enum class SphereStatus {
  kOk,            // its highlight was used in the light's solution
  kNoHighlight,   // nothing bright and compact on it
  kOccluded,      // something covers it (sequences: darker than its reference)
  kSpurious,      // a highlight the solution did not agree with
  kNearLimb,      // every candidate's normal too close to the limb
  kBlobTooLarge,  // the brightest blob too big (bloom, a window, the hand)
  kOutOfImage,    // its disc is not inside the image
  kSaturated,     // over half its disc clipped
  kDark,          // nearly black: nothing above the black level
};
// The status's name in reports ("ok", "no_highlight", ...).
const char* SphereStatusName(SphereStatus s);

// One sphere's outcome in one frame.
struct SphereTrack {
  SphereStatus status = SphereStatus::kNoHighlight;
  Eigen::Vector2d highlight_px = Eigen::Vector2d::Zero();  // distorted pixel
  double snr = 0;
  double elongation = 1;
  double contrast = 0;            // peak over the disc background (normalised)
  int blob_px = 0;                // pixels of the highlight above its half level
  int clipped_px = 0;             // of them, pixels at the clip level
  bool from_core = false;         // centred on a large clipped core (tracker/highlight_core.h)
  int candidates = 0;             // highlight candidates found in the disc
  double rival_flux_ratio = 0;    // the strongest other candidate's flux over the chosen one's
  double room_edge_fraction = 0;  // of the highlight's outline, the share the room hides
  double residual_px = 0;         // against the joint solution (used spheres)
  bool used = false;              // in the light solution
  bool windowed = false;          // found in the predicted window
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::Zero();  // this sphere's own reflected direction
                                                         // (unit, camera frame; ok and spurious)
};

// One frame's outcome.
struct FrameTrack {
  int64_t index = 0;
  bool accepted = false;
  std::string reason;        // why rejected (empty when accepted)
  bool motion_blur = false;  // the highlights are smeared by fast motion
  LightEstimate light;       // valid when light.ok
  std::vector<SphereTrack> spheres;
};

// The tracker. Track() is called once per frame in capture order.
class Tracker {
 public:
  // Precomputes each sphere's image disc (through the distortion). Throws std::invalid_argument
  // if the options fail Check() or a sphere is not in front of the camera.
  Tracker(TrackerSetup setup, TrackerOptions options);

  // Tracks one sensor frame (any channel count; the maximum over channels is used). In stills
  // mode the result depends on this frame alone.
  FrameTrack Track(const Frame& frame);
  // Tracks a normalised grey image (row-major width x height floats).
  FrameTrack Track(const float* grey, int width, int height, int64_t index);
  // Forgets the previous frames (prediction, references).
  void Reset();
  // A normalised grey frame with the spotlight off (width x height as the camera): in every later
  // highlight search it is subtracted from the frame's unclipped pixels, and the pixels where it
  // is itself near clipping (options.room_level) are left out (tracker/room_mask.h). Throws
  // std::invalid_argument for another size.
  void SetRoomImage(const float* grey, int width, int height);

  const TrackerSetup& setup() const { return setup_; }
  const TrackerOptions& options() const { return options_; }
  // The image disc of sphere i: centre and (inscribed) radius in distorted pixels.
  Eigen::Vector2d disc_center_px(int i) const { return discs_[i].center; }
  double disc_radius_px(int i) const { return discs_[i].radius; }

 private:
  struct Disc {
    Eigen::Vector2d center = Eigen::Vector2d::Zero();
    double radius = 0;
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // bounding box, inclusive
    std::vector<float> reference;          // running median of every second inner-disc pixel
    std::vector<float> scratch;            // this frame's samples
    double last_contrast = 0;              // contrast of the last accepted highlight
    // A blob position seen in whole-disc searches: `hits` times, last in frame `last`.
    struct Spot {
      Eigen::Vector2d px = Eigen::Vector2d::Zero();
      int hits = 0;
      int64_t last = 0;
    };
    std::vector<Spot> spots;  // candidates that may be static reflections of the room
  };
  // Marks the candidates of disc i that sit where blobs sat in many earlier frames (a lamp's or a
  // window's reflection does not move with the light); a whole-disc search also updates the spots.
  void MarkStatic(size_t i, bool whole_disc, int64_t index, HighlightDetection* det);
  // True if the disc differs from its reference (a hand); updates the reference otherwise.
  template <typename Getter>
  bool Occluded(const Getter& get, Disc* d) const;
  // True if a pixel of disc d outside the window [wx0, wx1] x [wy0, wy1] is brighter than the
  // window's peak (the window may hold a reflection while the highlight moved elsewhere).
  template <typename Getter>
  bool BrighterOutside(const Getter& get, const Disc& d, int wx0, int wy0, int wx1, int wy1,
                       double peak) const;
  template <typename Getter>
  FrameTrack TrackImpl(const Getter& get, int width, int height, int64_t index);
  // Picks each sphere's highlight among its candidates, solves the light from them and judges the
  // frame (tracker_select.cc): the steps below, in order.
  void Select(std::vector<HighlightDetection>& det,
              const std::vector<std::optional<Eigen::Vector2d>>& predicted, FrameTrack* out);
  // Drops the candidates whose normal is too close to the limb.
  void DropNearLimb(std::vector<HighlightDetection>& det, const ViewModel& vm,
                    FrameTrack* out) const;
  // The candidate per sphere (-1: none) of the light hypothesis that explains the most spheres.
  std::vector<int> ChooseCandidates(const std::vector<HighlightDetection>& det,
                                    const std::vector<std::optional<Eigen::Vector2d>>& predicted,
                                    const ViewModel& vm) const;
  // Writes the chosen candidates into the spheres' tracks; returns the spheres with one.
  std::vector<int> RecordChoice(const std::vector<HighlightDetection>& det,
                                const std::vector<int>& choice, const ViewModel& vm,
                                FrameTrack* out) const;
  // Solves the light, dropping the worst sphere while its residual says it disagrees; returns the
  // spheres used.
  std::vector<int> SolveDroppingWorst(std::vector<int> used, const ViewModel& vm,
                                      FrameTrack* out) const;
  // Accepts the frame or says why not.
  void Judge(const std::vector<int>& used, FrameTrack* out) const;
  void Predict(std::vector<std::optional<Eigen::Vector2d>>* predicted) const;
  // The observation of a highlight at `px` on sphere i; its σ grows as 1 / (1 - f) (at most 10x)
  // with the share f of its outline that the room's reflection hides (a centre from a short arc).
  HighlightObservation ObservationOf(int sphere, const Eigen::Vector2d& px,
                                     double room_edge_fraction = 0) const;
  ViewModel view() const;

  TrackerSetup setup_;
  TrackerOptions options_;
  std::vector<Disc> discs_;
  std::vector<uint8_t> room_;           // full-image room flags (SetRoomImage), or empty
  std::vector<float> room_grey_;        // full-image spotlight-off values (SetRoomImage), or empty
  std::vector<LightEstimate> history_;  // last accepted estimates (up to 2)
  int64_t last_index_ = -1;
};

}  // namespace pif
