#pragma once
// The ray tracer of the synthetic tabletop: primary rays through the distortion model, shadow rays,
// one mirror bounce into objects and a room environment, a blurred moving spotlight with a visible
// emitter, and a forearm occluder. Radiance is linear, W/(m^2 sr), three planes R, G, B.
//
// Radiometric convention: a point light of intensity I (W/sr) at distance d gives irradiance
// E = I cos(theta) / d^2; a surface returns radiance f_r * E with f_r = albedo / pi (Lambertian)
// + specular * (s + 8) / (8 pi) * (n.h)^s (normalized Blinn-Phong). The ideal directional light of
// The emitter seen in a curved mirror is far smaller than a pixel, so it is not ray traced: its
// image is added analytically (AddEmitterReflections): the energy of the emitter's reflected image
// (mirror reflectance * mean emitter radiance * its area in pixels, from the Jacobian of the
// reflection-law point) spread by a Gaussian lens PSF of sigma kPsfSigmaPx, centred exactly on the
// projected reflection-law point. The ideal directional light of
// RenderDirectional() has unit irradiance on a surface facing it, so a Lambertian patch returns
// albedo * max(0, n.l) / pi (times visibility).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "geometry/camera.h"
#include "pif/image.h"
#include "synth/geometry.h"
#include "synth/light_path.h"
#include "synth/scene.h"

namespace pif {

// What lights a render: point-light samples over the exposure (weighted equally) or one ideal
// directional light.
struct Lighting {
  bool directional = false;  // true: ideal directional light, unit irradiance, nothing else
  Eigen::Vector3d direction_in_table = Eigen::Vector3d::UnitZ();  // unit, towards the light
  std::vector<LightState> samples;  // point light over the exposure (directional == false)
  HandState hand;                   // the forearm, if active
};

// A surface hit in the table frame.
struct SurfaceHit {
  bool valid = false;
  double t = 0.0;                                    // distance along the ray, metres
  Eigen::Vector3d p = Eigen::Vector3d::Zero();       // point, table frame
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();      // outward unit normal, table frame
  int material = -1;                                 // index into the renderer's materials
  Eigen::Vector3d albedo = Eigen::Vector3d::Zero();  // diffuse albedo at p (texture applied)
};

// Renders one scene. Construction traces the static geometry once (the camera does not move);
// every Render*() is const and may run concurrently from several threads.
class Renderer {
 public:
  static constexpr double kPsfSigmaPx = 0.7;  // lens PSF of the emitter's mirror image, pixels
  // Throws std::invalid_argument if scene.Check() fails.
  explicit Renderer(const Scene& scene);

  const Scene& scene() const { return scene_; }
  // The camera as rendered (distortion zeroed when that nuisance is off).
  const Camera& camera() const { return camera_; }
  // The camera centre in the table frame.
  const Eigen::Vector3d& eye_in_table() const { return eye_; }

  // The lighting of frame i of a path: blur samples over [t_i, t_i + exposure] (or the midpoint).
  Lighting FrameLighting(const LightPath& path, int frame) const;
  // Linear radiance of every pixel (3 planes) under `lighting`: the traced image (equal to
  // TracePixel() at each pixel) plus AddEmitterReflections(). Pixels where the primary rays of the
  // 3x3 neighbourhood hit different objects (silhouettes), and a strong mirror's pixels within
  // kMirrorRimPx of its rim, are supersampled (kEdgeSamples rays), so object outlines are
  // anti-aliased; every other pixel is its centre ray.
  PlanarImage Render(const Lighting& lighting) const;
  // Radiance under an ideal directional light of unit irradiance towards `dir_in_table`: the true
  // plenoptic function sample for that direction (no ambient, environment, emitter or hand).
  PlanarImage RenderDirectional(const Eigen::Vector3d& dir_in_table) const;
  // Adds the emitter's image in every mirror-like sphere (see above) for each light sample.
  void AddEmitterReflections(const Lighting& lighting, PlanarImage* image) const;
  // Slow reference: radiance of the ray through a sub-pixel position, traced from scratch.
  Eigen::Vector3d TraceSample(const Eigen::Vector2d& pixel, const Lighting& lighting) const;
  // Slow reference of one traced pixel: TraceSample() at its centre, or for a silhouette pixel
  // the mean of TraceSample() over EdgeSampleOffset(0..kEdgeSamples-1).
  Eigen::Vector3d TracePixel(int x, int y, const Lighting& lighting) const;
  // True if pixel (x, y) is supersampled (a silhouette pixel, or near a strong mirror's rim).
  bool IsEdgePixel(int x, int y) const;
  // Silhouette pixels are supersampled with this many rays (a 2-D Hammersley point set).
  static constexpr int kEdgeSamples = 64;
  // Pixels of a strong mirror (reflectance >= kStrongMirror) this close to its rim (Chebyshev
  // distance, pixels) are supersampled too: the reflection there is compressed many times over.
  static constexpr int kMirrorRimPx = 4;
  static constexpr double kStrongMirror = 0.5;
  // Offset of edge sample k from the pixel centre, in [-0.5, 0.5)^2 pixels.
  static Eigen::Vector2d EdgeSampleOffset(int k);

  // Depth of the static scene: z in the camera frame, metres (0 where the ray escapes).
  const PlanarImage& depth() const { return depth_; }
  // Unit normals of the static scene in the camera frame, 3 planes (0 where the ray escapes).
  const PlanarImage& normals() const { return normals_; }

  // The world ray (table frame) through a (distorted) pixel position.
  Ray PixelRay(const Eigen::Vector2d& pixel) const;
  // Nearest hit of the static scene plus the hand (if active), t in (t_min, t_max).
  SurfaceHit Intersect(const Ray& ray, double t_min, double t_max, const HandState& hand) const;
  // True if the segment from p to q is blocked by an object or the hand.
  bool Blocked(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const HandState& hand) const;

 private:
  struct Secondary;  // a cached mirror bounce
  Eigen::Vector3d Radiance(const Ray& ray, const Lighting& lighting, int depth) const;
  Eigen::Vector3d Compose(const Ray& ray, const SurfaceHit& hit, const Lighting& lighting,
                          int depth, const uint64_t* masks, const Secondary* cached) const;
  Eigen::Vector3d ShadeSurface(const SurfaceHit& hit, const Eigen::Vector3d& to_eye,
                               const Lighting& lighting, const uint64_t* masks) const;
  Eigen::Vector3d ShadeMirror(const SurfaceHit& hit, const Ray& ray, const Lighting& lighting,
                              int depth, const Secondary* cached) const;
  Eigen::Vector3d EmitterOver(const Ray& ray, double t_surface, const Lighting& lighting,
                              double* coverage) const;
  Eigen::Vector3d EnvironmentRadiance(const Eigen::Vector3d& dir_in_table) const;
  Eigen::Vector3d Albedo(const SurfaceHit& hit) const;
  bool Occluded(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const HandState& hand,
                uint64_t mask) const;
  void TraceStaticScene();
  void TraceEdgePixels();
  Eigen::Vector3d ShadePrimary(const Ray& ray, const SurfaceHit& hit, int32_t secondary,
                               const Lighting& lighting, const uint64_t* masks) const;
  void TileMasks(const Lighting& lighting, int tile, std::vector<uint64_t>* masks) const;

  Scene scene_;
  Camera camera_;
  Eigen::Isometry3d table_from_cam_;
  Eigen::Vector3d eye_;
  std::vector<Material> materials_;     // 0 table, then spheres, boxes, reliefs, then the hand
  std::vector<Bound> occluder_bounds_;  // spheres, boxes, reliefs (the hand is bit 63)
  double cos_inner_ = 1.0, cos_outer_ = 0.0;
  // Static G-buffer.
  std::vector<Eigen::Vector3d> ray_dirs_;  // per pixel, table frame
  std::vector<SurfaceHit> primary_;        // per pixel
  struct Secondary {
    Ray ray;
    SurfaceHit hit;
  };
  std::vector<Secondary> secondary_;         // mirror bounces
  std::vector<int32_t> secondary_of_pixel_;  // -1 or index into secondary_
  // Silhouette pixels: edge_of_pixel_[i] is -1 or the first of kEdgeSamples consecutive entries
  // of the edge_* arrays (sub-sample ray, hit and -1 or index into secondary_).
  std::vector<int32_t> edge_of_pixel_;
  std::vector<Eigen::Vector3d> edge_dirs_;
  std::vector<SurfaceHit> edge_hits_;
  std::vector<int32_t> edge_secondary_;
  static constexpr int kTile = 16;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<Bound> tile_bounds_;  // bound of each tile's primary hit points (radius < 0: empty)
  PlanarImage depth_, normals_;
};

}  // namespace pif
