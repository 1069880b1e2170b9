#include "tracker/highlight_cap.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

}  // namespace

std::optional<HighlightCap> FitHighlightCap(const Camera& camera, const MirrorSphere& sphere,
                                            const std::vector<Eigen::Vector2d>& contour_px,
                                            const HighlightCapOptions& options) {
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(contour_px.size());
  for (const Eigen::Vector2d& px : contour_px) {
    ViewRay ray = PixelToRay(camera, px);
    // Orthographic rays start in the plane z = 0, through the sphere: start them in front of it.
    if (camera.projection == Projection::kOrthographic)
      ray.origin_in_cam.z() = sphere.center_in_cam.z() - 10 * sphere.radius;
    const std::optional<double> t =
        RaySphereDistance(ray.origin_in_cam, ray.dir_in_cam, sphere.center_in_cam, sphere.radius);
    if (t) {
      const Eigen::Vector3d p = ray.origin_in_cam + *t * ray.dir_in_cam;
      normals.push_back((p - sphere.center_in_cam) / sphere.radius);
    }
  }
  if (static_cast<int>(normals.size()) < options.min_points) return std::nullopt;
  // The rim of a cap lies in the plane n . a = c: the plane through the normals' mean whose normal
  // is the scatter matrix's smallest eigenvector.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& n : normals) mean += n;
  mean /= static_cast<double>(normals.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& n : normals) scatter += (n - mean) * (n - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d axis = eig.eigenvectors().col(0);
  if (axis.dot(mean) < 0) axis = -axis;
  // A contour that spans no plane (a line, a point) gives no axis.
  if (!(eig.eigenvalues()(1) > 1e-12)) return std::nullopt;
  const double c = axis.dot(mean);
  HighlightCap cap;
  cap.axis_in_cam = axis;
  cap.radius_deg = std::acos(std::clamp(c, -1.0, 1.0)) / kDeg;
  double sq = 0;
  for (const Eigen::Vector3d& n : normals) {
    const double a = std::acos(std::clamp(n.dot(axis), -1.0, 1.0)) / kDeg - cap.radius_deg;
    sq += a * a;
  }
  cap.rms_deg = std::sqrt(sq / static_cast<double>(normals.size()));
  cap.points = static_cast<int>(normals.size());
  if (!(cap.radius_deg <= options.max_radius_deg) || !(cap.rms_deg <= options.max_rms_deg))
    return std::nullopt;
  const Eigen::Vector3d point = sphere.center_in_cam + sphere.radius * axis;
  // The centre must face the camera (perspective: towards the origin; orthographic: towards -z).
  const Eigen::Vector3d to_eye = camera.projection == Projection::kOrthographic
                                     ? Eigen::Vector3d(-Eigen::Vector3d::UnitZ())
                                     : Eigen::Vector3d(-point);
  if (!(axis.dot(to_eye) > 0)) return std::nullopt;
  cap.center_px = ProjectToPixel(camera, point);
  return cap;
}

}  // namespace pif
