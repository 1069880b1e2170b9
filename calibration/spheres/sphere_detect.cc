#include "calibration/spheres/sphere_detect.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "pif/util/format.h"

namespace pif {

bool SphereDetectOptions::Check(std::string* why) const {
  if (!(min_radius_px >= 3)) return *why = "detect.min_radius_px must be >= 3", false;
  if (max_radius_px != 0 && !(max_radius_px > min_radius_px)) {
    return *why = "detect.max_radius_px must be 0 or > min_radius_px", false;
  }
  if (max_spheres < 1) return *why = "detect.max_spheres must be >= 1", false;
  if (!(min_edge_fraction > 0 && min_edge_fraction <= 1)) {
    return *why = "detect.min_edge_fraction must be in (0, 1]", false;
  }
  if (!(max_fit_rms_px > 0)) return *why = "detect.max_fit_rms_px must be > 0", false;
  if (hough_votes < 1) return *why = "detect.hough_votes must be >= 1", false;
  return true;
}

cv::Mat PixelMedian(const std::vector<cv::Mat>& frames) {
  cv::Mat out(frames[0].size(), CV_32FC1);
  std::vector<float> v(frames.size());
  const size_t n = frames[0].total();
  for (size_t i = 0; i < n; ++i) {
    for (size_t f = 0; f < frames.size(); ++f) v[f] = frames[f].ptr<float>()[i];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out.ptr<float>()[i] = v[v.size() / 2];
  }
  return out;
}

cv::Mat PixelMax(const std::vector<cv::Mat>& frames) {
  cv::Mat out = frames[0].clone();
  for (size_t f = 1; f < frames.size(); ++f) cv::max(out, frames[f], out);
  return out;
}

Status CheckFrameExposure(const cv::Mat& gray, const std::string& name) {
  constexpr double kClipped = 0.995;   // normalised value counted as clipped
  constexpr double kMaxClipped = 0.5;  // fraction of clipped pixels that makes a frame useless
  constexpr double kBlackMax = 0.02;   // a frame whose brightest pixels stay below is black
  std::vector<float> v(gray.begin<float>(), gray.end<float>());
  const size_t p99 = static_cast<size_t>(0.99 * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + p99, v.end());
  if (v[p99] < kBlackMax) {
    return Status::InvalidInput(name + " is black (99th percentile " + FormatFixed(v[p99], 3) +
                                " of full scale); open the exposure or remove the lens cap");
  }
  const double clipped = cv::countNonZero(gray >= kClipped) / static_cast<double>(gray.total());
  if (clipped > kMaxClipped) {
    return Status::InvalidInput(name + " is saturated (" + std::to_string(int(100 * clipped)) +
                                " % of pixels clipped); shorten the exposure");
  }
  return Status::Ok();
}

namespace {

// An 8-bit copy of `img` stretched to its 99.5th percentile, lightly blurred for the Hough vote.
cv::Mat ToHoughInput(const cv::Mat& img) {
  std::vector<float> v(img.begin<float>(), img.end<float>());
  const size_t k = static_cast<size_t>(0.995 * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  cv::Mat out, blurred;
  img.convertTo(out, CV_8UC1, 255.0 / std::max(1e-6f, v[k]));
  cv::GaussianBlur(out, blurred, cv::Size(5, 5), 1.2);
  return blurred;
}

// Mean and standard deviation of `img` over the annulus r0 <= |p - c| < r1.
std::pair<double, double> RingStats(const cv::Mat& img, const Eigen::Vector2d& c, double r0,
                                    double r1) {
  double s = 0, s2 = 0;
  int n = 0;
  for (int y = std::max(0, int(c.y() - r1)); y <= std::min(img.rows - 1, int(c.y() + r1)); ++y) {
    for (int x = std::max(0, int(c.x() - r1)); x <= std::min(img.cols - 1, int(c.x() + r1)); ++x) {
      const double d = std::hypot(x - c.x(), y - c.y());
      if (d < r0 || d >= r1) continue;
      const double v = img.at<float>(y, x);
      s += v;
      s2 += v * v;
      ++n;
    }
  }
  if (n == 0) return {0, 0};
  const double m = s / n;
  return {m, std::sqrt(std::max(0.0, s2 / n - m * m))};
}

// The `q` quantile (0..1) of `img` over the disc |p - c| < r; 0 if the disc holds no pixel.
double DiscQuantile(const cv::Mat& img, const Eigen::Vector2d& c, double r, double q) {
  std::vector<float> v;
  for (int y = std::max(0, int(c.y() - r)); y <= std::min(img.rows - 1, int(c.y() + r)); ++y) {
    for (int x = std::max(0, int(c.x() - r)); x <= std::min(img.cols - 1, int(c.x() + r)); ++x) {
      if (std::hypot(x - c.x(), y - c.y()) < r) v.push_back(img.at<float>(y, x));
    }
  }
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// The kind a sphere's appearance in the median image suggests: a matte white sphere is brighter
// than the table around it and smooth, a glossy black one dark and smooth, a mirror textured;
// anything else (a coloured diffuse ball) is unknown.
SphereKind Classify(const cv::Mat& median, const Ellipse& e) {
  const double r = 0.5 * (e.semi_major_px + e.semi_minor_px);
  const auto [in_mean, in_std] = RingStats(median, e.center_px, 0, 0.85 * r);
  const double ring_mean = RingStats(median, e.center_px, 1.15 * r, 1.5 * r).first;
  // A mirror shows the room's edges compressed: a busy interior (large Laplacian), where shading
  // across a matte or coloured ball is smooth.
  cv::Mat lap;
  cv::Laplacian(median, lap, CV_32F, 3);
  const double lap_mean = RingStats(cv::abs(lap), e.center_px, 0, 0.85 * r).first;
  // Glossy black: nine in ten of its pixels far darker than the table around it (it reflects a
  // few per cent of the room; a highlight the median kept covers a few pixels) and smooth, where
  // a mirror shows the room compressed, busy at the table's contrast. Bench seeds 1-24, relative
  // to the table: glossy black 90th percentile 0.13-0.33, mean |Laplacian| 0.05-0.25; the mirror's
  // Laplacian 0.63-3.2 (its 90th percentile went down to 0.13); the dimmest coloured ball's 90th
  // percentile 0.88. (A mean and std over the disc failed when the median kept a highlight.)
  if (DiscQuantile(median, e.center_px, 0.85 * r, 0.9) < 0.45 * ring_mean &&
      lap_mean < 0.4 * ring_mean) {
    return SphereKind::kGlossyBlack;
  }
  if (lap_mean > 0.8 * in_mean) return SphereKind::kMirror;
  if (in_mean > 1.2 * ring_mean && in_std < 0.6 * in_mean) return SphereKind::kMatteWhite;
  return SphereKind::kUnknown;
}

// Verifies a circle candidate on `images`: the best outline found by CollectSphereEdges.
bool Verify(const std::vector<std::vector<cv::Mat>>& images, const Eigen::Vector3f& circle,
            const SphereDetectOptions& options, DetectedSphere* out) {
  SphereCalibrationOptions cal;
  cal.edge.search_px = std::max(4.0, 0.5 * circle[2]);  // Hough circles can be far off
  cal.edge.step_px = 0.25;
  cal.outline_iterations = 3;
  cal.final_search_px = std::max(2.0, 0.06 * circle[2]);
  cal.candidate_max_width_px = 1e9;  // verification counts every edge, soft ones too
  cal.edge.smooth_px = 0.75;         // smoother than the fit: Hough circles can be far off
  cal.limb_model = false;            // verification counts edges; the fit locates them
  bool found = false;
  for (const std::vector<cv::Mat>& set : images) {
    Ellipse e;
    e.center_px = Eigen::Vector2d(circle[0], circle[1]);
    e.semi_major_px = e.semi_minor_px = circle[2];
    const std::vector<Eigen::Vector2d> pts = CollectSphereEdges(set, cal, &e);
    if (pts.size() < 5) continue;
    double sum2 = 0;
    for (const auto& p : pts) sum2 += std::pow(EllipseSampsonDistance(e, p), 2);
    const double fraction = static_cast<double>(pts.size()) / cal.edge.rays;
    const double rms = std::sqrt(sum2 / pts.size());
    if (fraction < options.min_edge_fraction || rms > options.max_fit_rms_px) continue;
    if (e.semi_minor_px < 0.8 * e.semi_major_px) continue;  // far from a sphere's outline
    if (!found || fraction > out->edge_fraction) {
      out->outline_px = e;
      out->edge_fraction = fraction;
      out->fit_rms_px = rms;
      found = true;
    }
  }
  return found;
}

}  // namespace

Status DetectSpheres(const std::vector<cv::Mat>& frames, const cv::Mat& mask,
                     const SphereDetectOptions& options, std::vector<DetectedSphere>* spheres,
                     int* dropped) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  if (frames.empty()) return Status::InvalidInput("no frames to detect spheres in");
  const cv::Size size = frames[0].size();
  if (!mask.empty() && mask.size() != size) {
    return Status::InvalidInput("the mask is " + std::to_string(mask.cols) + "x" +
                                std::to_string(mask.rows) + " but the frames are " +
                                std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  const cv::Mat median = frames.size() > 2 ? PixelMedian(frames) : frames[0];
  const cv::Mat maximum = PixelMax(frames);
  const std::vector<cv::Mat> images = {median, maximum};
  const std::vector<std::vector<cv::Mat>> verify_sets = {frames, {median}};
  const double max_r =
      options.max_radius_px > 0 ? options.max_radius_px : std::min(size.width, size.height) / 4.0;
  std::vector<cv::Vec3f> circles;
  for (const cv::Mat& img : images) {
    std::vector<cv::Vec3f> c;
    cv::HoughCircles(ToHoughInput(img), c, cv::HOUGH_GRADIENT, 1, 2 * options.min_radius_px, 100,
                     options.hough_votes, static_cast<int>(options.min_radius_px),
                     static_cast<int>(max_r));
    circles.insert(circles.end(), c.begin(), c.end());
  }
  cv::Mat labels;
  int regions = 0;
  if (!mask.empty()) regions = cv::connectedComponents(mask != 0, labels, 8, CV_32S) - 1;

  // Verify candidates; keep the best per overlapping group (and per mask region).
  std::vector<DetectedSphere> found;
  std::vector<int> region_of;
  for (const cv::Vec3f& c : circles) {
    const int cx = std::clamp(int(std::lround(c[0])), 0, size.width - 1);
    const int cy = std::clamp(int(std::lround(c[1])), 0, size.height - 1);
    const int region = mask.empty() ? 0 : labels.at<int>(cy, cx);
    if (!mask.empty() && region == 0) continue;
    bool duplicate = false;
    for (const DetectedSphere& d : found) {
      duplicate |= (d.outline_px.center_px - Eigen::Vector2d(c[0], c[1])).norm() <
                   0.5 * d.outline_px.semi_major_px;
    }
    if (duplicate) continue;
    DetectedSphere d;
    if (c[0] - c[2] < 1 || c[1] - c[2] < 1 || c[0] + c[2] > size.width - 2 ||
        c[1] + c[2] > size.height - 2) {
      DetectedSphere cut;
      if (Verify(verify_sets, Eigen::Vector3f(c[0], c[1], c[2]), options, &cut)) {
        return Status::InvalidInput("a sphere at pixel (" + std::to_string(int(c[0])) + ", " +
                                    std::to_string(int(c[1])) +
                                    ") is cut by the image border; move it fully into the frame");
      }
      continue;
    }
    if (!Verify(verify_sets, Eigen::Vector3f(c[0], c[1], c[2]), options, &d)) continue;
    found.push_back(d);
    region_of.push_back(region);
  }
  if (!mask.empty()) {  // the best candidate of each region
    std::vector<DetectedSphere> best(regions + 1);
    for (size_t i = 0; i < found.size(); ++i) {
      if (found[i].edge_fraction > best[region_of[i]].edge_fraction) best[region_of[i]] = found[i];
    }
    found.clear();
    for (int r = 1; r <= regions; ++r) {
      if (best[r].edge_fraction == 0) {
        return Status::InvalidInput("no sphere found in mask region " + std::to_string(r) +
                                    "; check the mask covers one whole sphere");
      }
      found.push_back(best[r]);
    }
  }
  if (found.empty()) {
    return Status::InvalidInput(
        "no sphere found; check the frames show the spheres, or give --mask around each");
  }
  // Best first; a candidate whose centre lies inside a better one's outline, or that overlaps it
  // by more than a quarter of its radius, is the same object (e.g. a sphere with and without its
  // shadow, or a reflection in a mirror) and drops; touching spheres overlap far less.
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.edge_fraction - a.fit_rms_px > b.edge_fraction - b.fit_rms_px;
  });
  std::vector<DetectedSphere> distinct;
  for (const DetectedSphere& d : found) {
    bool same = false;
    for (const DetectedSphere& k : distinct) {
      const double dist = (d.outline_px.center_px - k.outline_px.center_px).norm();
      const double gap = dist - d.outline_px.semi_major_px - k.outline_px.semi_major_px;
      same |= dist < std::max(d.outline_px.semi_major_px, k.outline_px.semi_major_px) ||
              gap < -0.25 * std::min(d.outline_px.semi_minor_px, k.outline_px.semi_minor_px);
      // A much weaker candidate touching a sphere is a shadow or a reflection next to it (two
      // real spheres touching both show their outlines clearly).
      same |= gap < 2 && d.edge_fraction < 0.85 * k.edge_fraction;
    }
    if (!same) distinct.push_back(d);
  }
  found = std::move(distinct);
  if (dropped) *dropped = std::max(0, static_cast<int>(found.size()) - options.max_spheres);
  if (static_cast<int>(found.size()) > options.max_spheres) found.resize(options.max_spheres);
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.outline_px.center_px.x() < b.outline_px.center_px.x();
  });
  for (size_t i = 0; i < found.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const double gap = (found[i].outline_px.center_px - found[j].outline_px.center_px).norm() -
                         found[i].outline_px.semi_major_px - found[j].outline_px.semi_major_px;
      if (gap < 2) {
        return Status::InvalidInput("two spheres touch in the image (near pixel " +
                                    std::to_string(int(found[i].outline_px.center_px.x())) + ", " +
                                    std::to_string(int(found[i].outline_px.center_px.y())) +
                                    "); move them apart");
      }
    }
    found[i].kind = Classify(median, found[i].outline_px);
  }
  *spheres = std::move(found);
  return Status::Ok();
}

cv::Mat DrawSphereReview(const cv::Mat& gray, const Camera& camera,
                         const std::vector<RigSphere>& spheres) {
  constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
  cv::Mat g8, bgr;
  gray.convertTo(g8, CV_8UC1, 255.0);
  cv::cvtColor(g8, bgr, cv::COLOR_GRAY2BGR);
  const auto fixed = [](const Eigen::Vector2d& p) {
    return cv::Point(int(std::lround(p.x() * (1 << kShift))),
                     int(std::lround(p.y() * (1 << kShift))));
  };
  for (size_t i = 0; i < spheres.size(); ++i) {
    const RigSphere& s = spheres[i];
    std::vector<Eigen::Vector2d> outline;
    Eigen::Vector2d centre;
    if (camera.projection == Projection::kPerspective) {
      outline = SphereSilhouettePoints(camera, s.center_in_cam, s.radius, 360);
      centre = ProjectToPixel(camera, s.center_in_cam);
    } else {
      for (int k = 0; k < 360; ++k)
        outline.push_back(s.ellipse.PointAt(k * std::numbers::pi / 180));
      centre = s.ellipse.center_px;
    }
    std::vector<cv::Point> poly;
    for (const auto& p : outline) poly.push_back(fixed(p));
    cv::polylines(bgr, poly, true, cv::Scalar(0, 255, 0), 1, cv::LINE_AA, kShift);
    const cv::Point c = fixed(centre);
    const int arm = 6 << kShift;
    cv::line(bgr, c - cv::Point(arm, 0), c + cv::Point(arm, 0), cv::Scalar(0, 0, 255), 1,
             cv::LINE_AA, kShift);
    cv::line(bgr, c - cv::Point(0, arm), c + cv::Point(0, arm), cv::Scalar(0, 0, 255), 1,
             cv::LINE_AA, kShift);
    const cv::Point label(int(centre.x() - s.ellipse.semi_major_px),
                          int(centre.y() - s.ellipse.semi_major_px - 6));
    cv::putText(bgr, std::to_string(i + 1) + " " + SphereKindName(s.kind), label,
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  return bgr;
}

}  // namespace pif
