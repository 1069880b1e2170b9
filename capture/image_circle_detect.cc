#include "capture/image_circle_detect.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "calibration/spheres/robust_outline.h"
#include "calibration/spheres/sphere_fit.h"
#include "pif/io/image_file.h"
#include "pif/srgb.h"

namespace pif {
namespace {

constexpr double kStretchLow = 0.01, kStretchHigh = 0.995;  // quantiles mapped to 0 and 1
constexpr double kCoarseBlurPx = 1.0;  // sigma of the blur before the coarse gradient
constexpr double kMinInside = 0.75;    // of a circle's rim samples inside the image
constexpr double kSearchRel = 0.03;    // refinement search, +- of the radius
constexpr double kInlierPx = 1.0;      // RANSAC inlier distance of the refinement, pixels

// The value at quantile q of `m` (CV_32F).
float Quantile(const cv::Mat& m, double q) {
  std::vector<float> v(m.begin<float>(), m.end<float>());
  const size_t k = static_cast<size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Each photograph sRGB-encoded (the eye's contrast: a dark sphere against a dark background is
// far apart in code values, not in linear light), as CV_32F in [0, 1].
std::vector<cv::Mat> EncodedFrames(const std::vector<TrackerImage>& images, int max_images) {
  std::vector<cv::Mat> frames;
  const size_t step = std::max<size_t>(1, (images.size() + max_images - 1) / max_images);
  for (size_t i = 0; i < images.size(); i += step) {
    const TrackerImage& im = images[i];
    cv::Mat f(im.height, im.width, CV_32F);
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        f.at<float>(y, x) = LinearToSrgb(im.grey[static_cast<size_t>(y) * im.width + x]);
    frames.push_back(f);
  }
  return frames;
}

// The per-pixel median of the frames, contrast-stretched to [0, 1].
cv::Mat StretchedMedian(const std::vector<cv::Mat>& frames) {
  cv::Mat med(frames[0].size(), CV_32F);
  std::vector<float> v(frames.size());
  for (int y = 0; y < med.rows; ++y)
    for (int x = 0; x < med.cols; ++x) {
      for (size_t k = 0; k < frames.size(); ++k) v[k] = frames[k].at<float>(y, x);
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      med.at<float>(y, x) = v[v.size() / 2];
    }
  const float lo = Quantile(med, kStretchLow), hi = Quantile(med, kStretchHigh);
  med = (med - lo) / std::max(1e-6f, hi - lo);
  return cv::min(cv::max(med, 0.0), 1.0);
}

// A coarse circle and its score (rim length on edges, coarse pixels).
struct Coarse {
  double x = 0, y = 0, r = 0, score = 0;
};

// Every circle of the coarse image scored; the best per centre, then the best non-overlapping.
std::vector<Coarse> CoarseCircles(const cv::Mat& small, const CircleDetectOptions& o, int count) {
  cv::Mat blur, gx, gy, mag;
  cv::GaussianBlur(small, blur, cv::Size(), kCoarseBlurPx);
  cv::Sobel(blur, gx, CV_32F, 1, 0, 3);
  cv::Sobel(blur, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  const float tau = Quantile(mag, o.edge_quantile);
  const int w = small.cols, h = small.rows, n = o.directions;
  // Edge maps per direction: the gradient across a circle's rim at that direction is strong.
  std::vector<cv::Mat> edge(n);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n, c = std::cos(a), s = std::sin(a);
    cv::Mat across = cv::abs(gx * c + gy * s);
    edge[k] = across >= tau;  // CV_8U 0/255
  }
  cv::Mat best(h, w, CV_64F, cv::Scalar(0)), best_r(h, w, CV_64F, cv::Scalar(0));
  const int side = std::min(w, h);
  cv::Mat hits(h, w, CV_32S), inside(h, w, CV_32S);
  for (double r = o.min_radius_rel * side; r <= o.max_radius_rel * side; r += 1.0) {
    hits.setTo(0), inside.setTo(0);
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      const int dx = static_cast<int>(std::lround(r * std::cos(a)));
      const int dy = static_cast<int>(std::lround(r * std::sin(a)));
      // For centre (x, y) the rim sample is (x + dx, y + dy).
      const int y0 = std::max(0, -dy), y1 = std::min(h, h - dy);
      const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
      for (int y = y0; y < y1; ++y) {
        const uint8_t* e = edge[k].ptr<uint8_t>(y + dy);
        int* hr = hits.ptr<int>(y);
        int* in = inside.ptr<int>(y);
        for (int x = x0; x < x1; ++x) hr[x] += e[x + dx] != 0, ++in[x];
      }
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (inside.at<int>(y, x) < kMinInside * n) continue;
        const double score = hits.at<int>(y, x) * r;  // rim length on edges
        if (score > best.at<double>(y, x))
          best.at<double>(y, x) = score, best_r.at<double>(y, x) = r;
      }
  }
  std::vector<Coarse> all;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (best.at<double>(y, x) > 0)
        all.push_back({double(x), double(y), best_r.at<double>(y, x), best.at<double>(y, x)});
  std::sort(all.begin(), all.end(),
            [](const Coarse& a, const Coarse& b) { return a.score > b.score; });
  std::vector<Coarse> out;
  for (const Coarse& c : all) {
    bool overlaps = false;
    for (const Coarse& k : out) overlaps |= std::hypot(c.x - k.x, c.y - k.y) < c.r + k.r;
    if (!overlaps) out.push_back(c);
    if (static_cast<int>(out.size()) >= count) break;
  }
  return out;
}

// The circle refined on the full-resolution frames; false when no outline is supported.
bool Refine(const std::vector<cv::Mat>& frames, ImageCircle* c) {
  Ellipse guess;
  guess.center_px = c->center_px;
  guess.semi_major_px = guess.semi_minor_px = c->radius_px;
  EdgeOptions eo;
  eo.search_px = std::max(4.0, kSearchRel * c->radius_px);
  eo.step_px = 0.5;
  eo.smooth_px = 1.0;
  const std::vector<EdgeCandidate> cand = FindEdgeCandidates(frames, guess, eo);
  RobustOutlineOptions ro;
  ro.inlier_px = kInlierPx;
  const std::optional<RobustOutlineResult> r = RobustOutline(cand, guess, ro);
  if (!r) return false;
  c->center_px = r->outline_px.center_px;
  c->radius_px = 0.5 * (r->outline_px.semi_major_px + r->outline_px.semi_minor_px);
  return true;
}

}  // namespace

bool CircleDetectOptions::Check(std::string* why) const {
  if (coarse_side_px < 32) return *why = "coarse_side_px must be >= 32", false;
  if (!(min_radius_rel > 0 && min_radius_rel < max_radius_rel && max_radius_rel <= 1))
    return *why = "0 < min_radius_rel < max_radius_rel <= 1 is required", false;
  if (directions < 16) return *why = "directions must be >= 16", false;
  if (!(edge_quantile > 0 && edge_quantile < 1))
    return *why = "edge_quantile must be in (0, 1)", false;
  if (max_images < 1) return *why = "max_images must be >= 1", false;
  return true;
}

Status DetectImageCircles(const std::vector<TrackerImage>& images, int max_spheres,
                          std::vector<ImageCircle>* circles, const CircleDetectOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument("CircleDetectOptions: " + why);
  if (images.empty()) return Status::InvalidInput("no photograph to find the sphere in");
  const std::vector<cv::Mat> frames = EncodedFrames(images, o.max_images);
  const cv::Mat med = StretchedMedian(frames);
  const double scale =
      std::min(1.0, static_cast<double>(o.coarse_side_px) / std::min(med.cols, med.rows));
  cv::Mat small;
  cv::resize(med, small, cv::Size(), scale, scale, cv::INTER_AREA);
  circles->clear();
  for (const Coarse& k : CoarseCircles(small, o, max_spheres)) {
    ImageCircle c{{(k.x + 0.5) / scale - 0.5, (k.y + 0.5) / scale - 0.5}, k.r / scale};
    if (Refine(frames, &c)) circles->push_back(c);
  }
  if (circles->empty())
    return Status::InvalidInput(
        "no sphere found in the photographs; give it with --circle x,y,r or --mask");
  return Status::Ok();
}

}  // namespace pif
