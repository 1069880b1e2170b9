#pragma once
// The image a hypothesised mirror sphere predicts near its rim, from the table the same frames
// show (see mirror_reflection.h). Internal to calibration/mirror/mirror_reflection.cc.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "calibration/mirror/mirror_reflection.h"
#include "calibration/spheres/sphere_fit.h"
#include "geometry/camera.h"
#include "geometry/mirror_sphere.h"
#include "geometry/sphere_image.h"

namespace pif::mirror_detail {

constexpr double kHingeRadPerUnit = 1.0 * M_PI / 180;  // a hinged table's turn per unit of p[2]

constexpr double kRayStartM = 1e-9;  // metres: rays from a surface start this far along

// A hypothesised sphere from pixel-scaled parameters: the image centre moved by (p0, p1) pixels
// and the apparent radius grown by p2 pixels, around the guess.
struct SphereFrame {
  Eigen::Vector3d c0, e1, e2, u0;
  double d0 = 0, f = 0, r = 0;

  Plane plane;                      // the table (for a hinge: turned by p[2] about it)
  std::optional<TableHinge> hinge;  // the table may turn about this line

  SphereFrame(const Eigen::Vector3d& guess, double radius, double focal_px,
              const Plane& table = Plane(), const std::optional<TableHinge>& table_hinge = {})
      : c0(guess), d0(guess.norm()), f(focal_px), r(radius), plane(table), hinge(table_hinge) {
    u0 = guess / d0;
    e1 = (Eigen::Vector3d::UnitX() - u0.x() * u0).normalized();
    e2 = u0.cross(e1);
  }
  Eigen::Vector3d Centre(const Eigen::Vector3d& p) const {
    return c0 + (d0 / f) * (p[0] * e1 + p[1] * e2) - (d0 * d0 / (f * r)) * p[2] * u0;
  }
  // The sphere and the table of parameters p: without a hinge, the centre moved and the table
  // as given; with one, p[2] turns the table about the hinge by p[2] * kHingeRadPerUnit and the
  // sphere rests on it, its centre on the view ray through the moved image centre.
  void Pose(const Eigen::Vector3d& p, Eigen::Vector3d* c, Plane* table) const {
    if (!hinge) {
      *c = Centre(p);
      *table = plane;
      return;
    }
    const Eigen::Vector3d axis = (hinge->b_in_cam - hinge->a_in_cam).normalized();
    table->normal_in_cam = Eigen::AngleAxisd(p[2] * kHingeRadPerUnit, axis) * plane.normal_in_cam;
    table->distance = -table->normal_in_cam.dot(hinge->a_in_cam);
    const Eigen::Vector3d u = (c0 + (d0 / f) * (p[0] * e1 + p[1] * e2)).normalized();
    *c = (r - table->distance) / table->normal_in_cam.dot(u) * u;
  }
  // The parameters of a centre, without a hinge (the inverse of Centre).
  Eigen::Vector3d Params(const Eigen::Vector3d& c) const {
    const Eigen::Vector3d dc = c - c0;
    return {dc.dot(e1) * f / d0, dc.dot(e2) * f / d0, -dc.dot(u0) * f * r / (d0 * d0)};
  }
  // The parameters of a sphere and its table (the inverse of Pose): with a hinge, the image
  // centre's shift and the table's turn about the hinge from `plane`.
  Eigen::Vector3d ParamsOf(const Eigen::Vector3d& c, const Plane& table) const {
    if (!hinge) return Params(c);
    const Eigen::Vector3d v = c * (d0 / c.dot(u0)) - c0;  // on c's ray, as deep as c0 along u0
    const Eigen::Vector3d axis = (hinge->b_in_cam - hinge->a_in_cam).normalized();
    const double turn_rad = std::atan2(plane.normal_in_cam.cross(table.normal_in_cam).dot(axis),
                                       plane.normal_in_cam.dot(table.normal_in_cam));
    return {v.dot(e1) * f / d0, v.dot(e2) * f / d0, turn_rad / kHingeRadPerUnit};
  }
};

// How to read the table at an image point: directly, or near the mirror extrapolated along the
// radial line from two points beyond the clean distance: (1 + k) F(a) - k F(b).
struct Tap {
  Eigen::Vector2f a = Eigen::Vector2f::Zero(), b = Eigen::Vector2f::Zero();
  float k = 0;
};

// One point of a pixel's square, with its view ray.
struct Subsample {
  Eigen::Vector3d ray_in_cam;
  Eigen::Vector2d px;
  int pixel = 0;
};

// What one subsample sees for a hypothesised sphere.
enum class Sees { kTable, kReflectedTable, kRoom, kUnknown };

class Predictor {
 public:
  // `clipped`: per frame, CV_8UC1, non-zero where the frame is clipped (saturated, or in a
  // colour channel).
  Predictor(const Camera& camera, const std::vector<cv::Mat>& frames,
            const std::vector<cv::Mat>& clipped, const Eigen::Vector3d& guess, double radius,
            const Plane& plane, const std::optional<TableHinge>& hinge,
            const std::vector<OccludingSphere>& others, const MirrorReflectionOptions& o)
      : camera_(camera),
        frames_(frames),
        clipped_(clipped),
        frame_(guess, radius, camera.fx_px, plane, hinge),
        others_(others),
        o_(o) {
    centre_px_ = ProjectToPixel(camera, guess);
    alpha0_ = std::asin(std::min(1.0, radius / guess.norm()));
    rho_px_ = camera.fx_px * std::tan(alpha0_) * 1.2;
    BuildPixels();
  }

  int pixel_count() const { return static_cast<int>(pixels_.size()); }

  // Signed angular distance of a pixel's ray outside the guessed rim, in pixels.
  double RimDistancePx(const Eigen::Vector2d& px) const {
    const Eigen::Vector3d ray = PixelToRay(camera_, px).dir_in_cam;
    return camera_.fx_px * (std::acos(std::clamp(ray.dot(frame_.u0), -1.0, 1.0)) - alpha0_);
  }

  // The tap reading the table at `px` (extrapolated within clean_px of the guessed rim, on
  // either side: a hypothesis may be smaller than the guess); false if it lies deep inside the
  // guess or outside the image.
  bool MakeTap(const Eigen::Vector2d& px, Tap* tap) const {
    const double w = frames_[0].cols, h = frames_[0].rows;
    const auto inside = [&](const Eigen::Vector2d& p) {
      return p.x() >= 0 && p.y() >= 0 && p.x() <= w - 1 && p.y() <= h - 1;
    };
    tap->a = px.cast<float>();
    tap->k = 0;
    const Eigen::Vector2d radial = px - centre_px_;
    if (radial.norm() < rho_px_ + o_.clean_px + 3) {
      const double d = RimDistancePx(px);
      if (d < -o_.clean_px) return false;  // well inside the guess: no table to extrapolate
      if (d < o_.clean_px) {
        const Eigen::Vector2d dir = radial.normalized();
        const Eigen::Vector2d a = px + (o_.clean_px - d) * dir;
        tap->a = a.cast<float>();
        tap->b = (a + dir).cast<float>();
        tap->k = static_cast<float>(o_.clean_px - d);
        if (!inside(a + dir)) return false;
      }
    }
    return inside(tap->a.cast<double>());
  }

  // What subsample `s` sees for the sphere centred at `c`, and where to read it.
  Sees Trace(const Subsample& s, const Eigen::Vector3d& c, const Plane& table, Tap* tap,
             Eigen::Vector3d* reflected = nullptr) const {
    const Eigen::Vector3d o = Eigen::Vector3d::Zero();
    const std::optional<double> t =
        RaySphereDistance(o, s.ray_in_cam, c, frame_.r, kRayStartM, 1e9);
    if (!t) return MakeTap(s.px, tap) ? Sees::kTable : Sees::kUnknown;
    const Eigen::Vector3d p = *t * s.ray_in_cam;
    const Eigen::Vector3d n = (p - c) / frame_.r;
    const Eigen::Vector3d v = s.ray_in_cam - 2 * s.ray_in_cam.dot(n) * n;
    if (reflected) *reflected = v;
    const double nv = table.normal_in_cam.dot(v);
    if (nv >= -1e-9) return Sees::kRoom;  // never meets the table
    const double dist = (-table.distance - table.normal_in_cam.dot(p)) / nv;
    if (!(dist > 0)) return Sees::kRoom;
    const Eigen::Vector3d q = p + dist * v;
    for (const OccludingSphere& other : others_) {
      if (RaySphereDistance(p, v, other.center_in_cam, other.radius, kRayStartM, dist))
        return Sees::kUnknown;
    }
    const double qn = q.norm();
    const Eigen::Vector3d to_q = q / qn;
    if (q.z() <= 0 || RaySphereDistance(o, to_q, c, frame_.r, kRayStartM, qn * (1 - 1e-9)))
      return Sees::kUnknown;
    for (const OccludingSphere& other : others_) {
      if (RaySphereDistance(o, to_q, other.center_in_cam, other.radius, kRayStartM, qn))
        return Sees::kUnknown;
    }
    return MakeTap(ProjectToPixel(camera_, q), tap) ? Sees::kReflectedTable : Sees::kUnknown;
  }

  // The table read through a tap in frame f.
  double Read(const Tap& t, int f) const {
    double a = 0, b = 0;
    SampleBilinear(frames_[f], t.a.x(), t.a.y(), &a);
    if (t.k == 0) return a;
    SampleBilinear(frames_[f], t.b.x(), t.b.y(), &b);
    return (1 + t.k) * a - t.k * b;
  }

  // Whether a pixel a tap reads from (bilinearly) is clipped in frame f.
  bool TapClipped(const Tap& t, int f) const {
    const auto near = [&](const Eigen::Vector2f& q) {
      const int x = std::clamp(static_cast<int>(std::floor(q.x())), 0, clipped_[f].cols - 2);
      const int y = std::clamp(static_cast<int>(std::floor(q.y())), 0, clipped_[f].rows - 2);
      const uint8_t* r0 = clipped_[f].ptr<uint8_t>(y);
      const uint8_t* r1 = clipped_[f].ptr<uint8_t>(y + 1);
      return (r0[x] | r0[x + 1] | r1[x] | r1[x + 1]) != 0;
    };
    return near(t.a) || (t.k != 0 && near(t.b));
  }

  // Per pixel and frame: a = observed - direct table, m = reflected table (times R it should
  // equal a up to a constant per pixel). `valid` marks pixels all of whose subsamples were known,
  // `usable` (pixels x frames) 1 where neither the pixel nor a point of the table predicting it
  // is clipped in that frame, else 0: a table clipping in one colour channel reads too dark in
  // the grey mean, and its reflection, dimmed by R, does not clip. `sheen` (per pixel) is the
  // mean over its square of 1 - cos of the angle the mirror turns the view ray by, where it sees
  // the table: 0 at the rim, where the mirror sees the table as the camera does, and growing
  // inward, as a varnished table's sheen differs between the two views (each only filled when
  // non-null).
  void Predict(const Eigen::Vector3d& p, Eigen::MatrixXd* a, Eigen::MatrixXd* m,
               std::vector<char>* valid, Eigen::MatrixXd* usable = nullptr,
               Eigen::VectorXd* sheen = nullptr) const {
    const int nf = static_cast<int>(frames_.size()), np = pixel_count();
    Eigen::Vector3d c;
    Plane table;
    frame_.Pose(p, &c, &table);
    const double w = 1.0 / (o_.subsamples * o_.subsamples);
    a->setZero(np, nf);
    m->setZero(np, nf);
    if (valid) valid->assign(np, 1);
    if (usable) *usable = (1.0 - observed_clipped_.cast<double>().array()).matrix();
    if (sheen) sheen->setZero(np);
    Tap tap;
    Eigen::Vector3d reflected;
    for (const Subsample& s : subs_) {
      const Sees sees = Trace(s, c, table, &tap, &reflected);
      if (sheen && sees == Sees::kReflectedTable) {
        (*sheen)(s.pixel) += w * (1 - reflected.dot(s.ray_in_cam));  // 0 at the rim
      }
      if (sees == Sees::kUnknown && valid) (*valid)[s.pixel] = 0;
      if (usable && (sees == Sees::kTable || sees == Sees::kReflectedTable)) {
        for (int f = 0; f < nf; ++f) {
          if ((*usable)(s.pixel, f) != 0 && TapClipped(tap, f)) (*usable)(s.pixel, f) = 0;
        }
      }
      if (sees == Sees::kTable) {
        for (int f = 0; f < nf; ++f) (*a)(s.pixel, f) -= w * Read(tap, f);
      } else if (sees == Sees::kReflectedTable) {
        for (int f = 0; f < nf; ++f) (*m)(s.pixel, f) += w * Read(tap, f);
      }
    }
    for (int i = 0; i < np; ++i) {
      for (int f = 0; f < nf; ++f) (*a)(i, f) += observed_(i, f);
    }
  }

  // Keeps only the pixels marked in `keep`.
  void KeepPixels(const std::vector<char>& keep) {
    std::vector<int> new_index(pixels_.size(), -1);
    std::vector<Eigen::Vector2i> pixels;
    for (size_t i = 0; i < pixels_.size(); ++i) {
      if (!keep[i]) continue;
      new_index[i] = static_cast<int>(pixels.size());
      pixels.push_back(pixels_[i]);
    }
    std::vector<Subsample> subs;
    for (Subsample s : subs_) {
      if (new_index[s.pixel] < 0) continue;
      s.pixel = new_index[s.pixel];
      subs.push_back(s);
    }
    Eigen::MatrixXd observed(pixels.size(), frames_.size());
    Eigen::Matrix<char, Eigen::Dynamic, Eigen::Dynamic> observed_clipped(pixels.size(),
                                                                         frames_.size());
    for (size_t i = 0; i < pixels_.size(); ++i) {
      if (new_index[i] < 0) continue;
      observed.row(new_index[i]) = observed_.row(i);
      observed_clipped.row(new_index[i]) = observed_clipped_.row(i);
    }
    pixels_.swap(pixels);
    subs_.swap(subs);
    observed_.swap(observed);
    observed_clipped_.swap(observed_clipped);
  }

  const SphereFrame& frame() const { return frame_; }
  const std::vector<Eigen::Vector2i>& pixels() const { return pixels_; }

 private:
  // The pixels of the band around the guessed rim, unclipped in at least min_frames frames, and
  // their subsamples.
  void BuildPixels() {
    const int n = o_.subsamples;
    const int x0 = std::max(1, static_cast<int>(centre_px_.x() - rho_px_ - 4));
    const int x1 = std::min(frames_[0].cols - 2, static_cast<int>(centre_px_.x() + rho_px_ + 4));
    const int y0 = std::max(1, static_cast<int>(centre_px_.y() - rho_px_ - 4));
    const int y1 = std::min(frames_[0].rows - 2, static_cast<int>(centre_px_.y() + rho_px_ + 4));
    std::vector<double> values;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double d = RimDistancePx(Eigen::Vector2d(x, y));
        if (d < -o_.band_in_px || d > o_.band_out_px) continue;
        values.clear();
        int unclipped = 0;
        for (size_t f = 0; f < frames_.size(); ++f) {
          values.push_back(frames_[f].at<float>(y, x));
          unclipped += clipped_[f].at<uint8_t>(y, x) == 0;
        }
        if (unclipped < o_.min_frames) continue;
        const int index = static_cast<int>(pixels_.size());
        pixels_.emplace_back(x, y);
        const auto nf = static_cast<Eigen::Index>(frames_.size());
        observed_.conservativeResize(index + 1, nf);
        observed_clipped_.conservativeResize(index + 1, nf);
        for (size_t f = 0; f < values.size(); ++f) {
          observed_(index, f) = values[f];
          observed_clipped_(index, f) = clipped_[f].at<uint8_t>(y, x) != 0;
        }
        for (int j = 0; j < n; ++j) {
          for (int i = 0; i < n; ++i) {
            Subsample s;
            s.px = Eigen::Vector2d(x - 0.5 + (i + 0.5) / n, y - 0.5 + (j + 0.5) / n);
            s.ray_in_cam = PixelToRay(camera_, s.px).dir_in_cam;
            s.pixel = index;
            subs_.push_back(s);
          }
        }
      }
    }
  }

  const Camera& camera_;
  const std::vector<cv::Mat>& frames_;
  const std::vector<cv::Mat>& clipped_;
  SphereFrame frame_;
  std::vector<OccludingSphere> others_;
  MirrorReflectionOptions o_;
  Eigen::Vector2d centre_px_;
  double alpha0_ = 0, rho_px_ = 0;
  std::vector<Eigen::Vector2i> pixels_;
  std::vector<Subsample> subs_;
  Eigen::MatrixXd observed_;                                              // pixels x frames
  Eigen::Matrix<char, Eigen::Dynamic, Eigen::Dynamic> observed_clipped_;  // pixels x frames
};

}  // namespace pif::mirror_detail
