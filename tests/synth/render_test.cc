#include <gtest/gtest.h>

#include <cmath>

#include "synth/renderer.h"
#include "synth/synthetic_source.h"
#include "synth/truth.h"

namespace pif {
namespace {

constexpr double kHighlightTol = 0.01;  // px: the bound for the reflection law
constexpr double kFloatRel = 1e-6;      // radiance is stored as float

// The default scene at 160x120 (intrinsics scaled) so tests stay fast under sanitizers.
Scene SmallScene() {
  Scene s = DefaultScene();
  s.camera.width_px = 160;
  s.camera.height_px = 120;
  s.camera.fx_px = s.camera.fy_px = 140.0;
  s.camera.cx_px = 79.5;
  s.camera.cy_px = 59.5;
  return s;
}

int SphereIndex(const Scene& s, SphereKind kind) {
  for (size_t i = 0; i < s.spheres.size(); ++i)
    if (s.spheres[i].kind == kind) return static_cast<int>(i);
  return -1;
}

// Maximizes f over a square around `start` by alternating golden-section searches.
Eigen::Vector2d Maximize(const std::function<double(const Eigen::Vector2d&)>& f,
                         Eigen::Vector2d start, double half) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int round = 0; round < 12; ++round) {
    for (int axis = 0; axis < 2; ++axis) {
      double a = start[axis] - half, b = start[axis] + half;
      for (int it = 0; it < 60; ++it) {
        const double c = b - g * (b - a), d = a + g * (b - a);
        Eigen::Vector2d pc = start, pd = start;
        pc[axis] = c;
        pd[axis] = d;
        (f(pc) > f(pd) ? b : a) = (f(pc) > f(pd) ? d : c);
      }
      start[axis] = 0.5 * (a + b);
    }
    half *= 0.5;
  }
  return start;
}

// The highlight in the rendered image is centred where the reflection law says: the sub-pixel
// position whose ray, reflected by the sphere, passes through the light's centre (found here by
// an independent search), to a hundredth of a pixel; and the truth's highlight_px agrees.
TEST(Render, MirrorHighlightFollowsReflectionLaw) {
  Scene scene = SmallScene();
  scene.nuisances.motion_blur = false;
  scene.nuisances.hand = false;
  const SyntheticCapture capture(scene, 8, 7);
  const Renderer& renderer = capture.renderer();
  const int mirror = SphereIndex(scene, SphereKind::kMirror);
  const SphereObject& s = scene.spheres[mirror];
  int checked = 0;
  for (int frame = 0; frame < 8; ++frame) {
    const FrameTruth truth = capture.FrameTruthOf(frame);
    const SphereFrameTruth& st = truth.spheres[mirror];
    if (!st.highlight_visible) continue;
    const Lighting lighting = renderer.FrameLighting(capture.path(), frame);
    ASSERT_EQ(lighting.samples.size(), 1u);
    const Eigen::Vector3d light = lighting.samples[0].position_in_table;
    auto closeness = [&](const Eigen::Vector2d& px) {
      const Ray ray = renderer.PixelRay(px);
      PrimHit h;
      if (!IntersectSphere(ray, s.center_in_table, s.radius, 0.0, 1e9, &h)) return -1.0;
      const Eigen::Vector3d p = ray.o + h.t * ray.d;
      const Eigen::Vector3d r = ray.d - 2 * ray.d.dot(h.n) * h.n;
      const Eigen::Vector3d v = light - p;
      return -(v - v.dot(r) * r).norm();  // minus the miss distance at the light
    };
    const Eigen::Vector2d law_px = Maximize(closeness, st.highlight_px, 1.0);
    EXPECT_LT((law_px - st.highlight_px).norm(), kHighlightTol) << "frame " << frame;
    PlanarImage splat(160, 120, 3);
    renderer.AddEmitterReflections(lighting, &splat);
    Eigen::Vector2d sum(0, 0);
    double mass = 0;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x)
        if ((Eigen::Vector2d(x, y) - law_px).norm() < 6) {
          sum += splat.at(x, y, 1) * Eigen::Vector2d(x, y);
          mass += splat.at(x, y, 1);
        }
    ASSERT_GT(mass, 0.0);
    EXPECT_LT((sum / mass - law_px).norm(), kHighlightTol) << "frame " << frame;
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST(Render, ShadowsFallWhereGeometrySays) {
  Scene scene = SmallScene();
  scene.nuisances.texture = false;
  const Renderer renderer(scene);
  const Eigen::Vector3d omega = Eigen::Vector3d(0.0, 1.0, 0.5).normalized();
  const PlanarImage lit = renderer.RenderDirectional(omega);
  int shadowed = 0, checked = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      const Ray ray = renderer.PixelRay(Eigen::Vector2d(x, y));
      const SurfaceHit hit = renderer.Intersect(ray, 0.0, 1e9, HandState());
      if (!hit.valid || hit.material != 0) continue;  // table pixels only
      if (renderer.IsEdgePixel(x, y)) continue;       // anti-aliased: not one ray
      // Independent test: does the ray towards the light pass within a radius of a sphere
      // centre, or through a box or relief (analytic primitives)?
      bool blocked = false;
      double margin = 1e9;
      for (const SphereObject& s : scene.spheres) {
        const Eigen::Vector3d v = s.center_in_table - hit.p;
        const double along = v.dot(omega);
        const double miss = (v - along * omega).norm();
        if (along > 0) {
          blocked |= miss < s.radius;
          margin = std::min(margin, std::abs(miss - s.radius));
        }
      }
      PrimHit h;
      const Ray to_light{hit.p + 1e-6 * hit.n, omega};
      for (const BoxObject& b : scene.boxes) blocked |= IntersectBox(to_light, b, 0.0, 1e9, &h);
      for (const ReliefObject& r : scene.reliefs)
        blocked |= IntersectRelief(to_light, r, 0.0, 1e9, &h);
      if (margin < 1e-6) continue;  // on a shadow edge
      const double value = lit.at(x, y, 1);
      ++checked;
      if (blocked) {
        ++shadowed;
        EXPECT_EQ(value, 0.0) << x << "," << y;
      } else {
        EXPECT_GT(value, 0.0) << x << "," << y;
      }
    }
  }
  EXPECT_GT(shadowed, 50);
  EXPECT_GT(checked, 5000);
  // Switched off, the shadows vanish.
  scene.nuisances.shadows = false;
  const PlanarImage unshadowed = Renderer(scene).RenderDirectional(omega);
  int dark = 0;
  for (size_t i = 0; i < unshadowed.plane_size(); ++i)
    dark += lit.plane(1)[i] == 0 && unshadowed.plane(1)[i] > 0;
  EXPECT_GE(dark, shadowed);
}

// Convention: unit irradiance on a surface facing the light, so a Lambertian patch returns
// albedo * max(0, n.l) / pi.
TEST(Render, DirectionalLambertianIsAlbedoCosOverPi) {
  const Scene scene = SmallScene();
  const Renderer renderer(scene);
  const int white = SphereIndex(scene, SphereKind::kMatteWhite);
  const SphereObject& s = scene.spheres[white];
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.5, 0.8)}) {
    const Eigen::Vector3d omega = dir.normalized();
    const PlanarImage image = renderer.RenderDirectional(omega);
    int count = 0;
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 160; ++x) {
        const Ray ray = renderer.PixelRay(Eigen::Vector2d(x, y));
        const SurfaceHit hit = renderer.Intersect(ray, 0.0, 1e9, HandState());
        if (!hit.valid || hit.material != white + 1) continue;
        if (renderer.IsEdgePixel(x, y)) continue;  // anti-aliased: not one ray
        PrimHit h;
        ASSERT_TRUE(IntersectSphere(ray, s.center_in_table, s.radius, 0.0, 1e9, &h));
        const double expected = 0.85 * std::max(0.0, h.n.dot(omega)) / M_PI;
        EXPECT_NEAR(image.at(x, y, 0), expected, kFloatRel * 0.85 / M_PI) << x << "," << y;
        ++count;
      }
    }
    EXPECT_GT(count, 30);
  }
}

TEST(Render, ImageMatchesSlowReferenceTrace) {
  Scene scene = SmallScene();
  scene.nuisances.hand_probability = 0.5;  // make hand frames common
  const SyntheticCapture capture(scene, 12, 3);
  int hand_frames = 0;
  for (int frame = 0; frame < 12; ++frame) {
    const Lighting lighting = capture.renderer().FrameLighting(capture.path(), frame);
    hand_frames += lighting.hand.active;
    PlanarImage image = capture.renderer().Render(lighting);
    PlanarImage splat(160, 120, 3);
    capture.renderer().AddEmitterReflections(lighting, &splat);
    for (size_t i = 0; i < image.data().size(); ++i) image.data()[i] -= splat.data()[i];
    for (int y = 0; y < 120; y += 7) {
      for (int x = 0; x < 160; x += 5) {
        const Eigen::Vector3d ref = capture.renderer().TracePixel(x, y, lighting);
        for (int c = 0; c < 3; ++c) {
          if (splat.at(x, y, c) == 0.0f) {
            EXPECT_FLOAT_EQ(image.at(x, y, c), static_cast<float>(ref[c]));
          }
        }
      }
    }
  }
  EXPECT_GT(hand_frames, 0);
}

// Silhouette pixels are anti-aliased: under uniform ambient light on a black table (no
// environment), a matte sphere's edge pixel is its albedo x ambient times the fraction of the pixel
// the sphere covers, which a dense 32x32 sampling of the pixel gives independently.
TEST(Render, SilhouettePixelsAreAreaCoverage) {
  constexpr int kDense = 32;              // reference samples per pixel side
  constexpr double kMaxCoverage = 0.1;    // worst pixel: 16 stratified rays vs the true area
  constexpr double kMeanCoverage = 0.02;  // mean over the outline
  Scene scene = SmallScene();
  scene.table.albedo_a.setZero();
  scene.table.albedo_b.setZero();
  scene.nuisances.environment = false;
  scene.nuisances.emitter_visible = false;
  const Renderer renderer(scene);
  const int matte = SphereIndex(scene, SphereKind::kMatteWhite);
  const SphereObject& sphere = scene.spheres[matte];
  const Lighting ambient_only;  // no light samples: only the ambient term remains
  const PlanarImage image = renderer.Render(ambient_only);
  const double full = sphere.material.albedo.x() * scene.environment.ambient.x();
  const Eigen::Vector3d c_cam = scene.cam_from_table * sphere.center_in_table;
  const Eigen::Vector2d c_px = ProjectToPixel(renderer.camera(), c_cam);
  const int reach = static_cast<int>(renderer.camera().fx_px * sphere.radius / c_cam.z()) + 3;
  double sum_err = 0, aliased_err = 0;
  int edges = 0;
  for (int y = int(c_px.y()) - reach; y <= int(c_px.y()) + reach; ++y) {
    for (int x = int(c_px.x()) - reach; x <= int(c_px.x()) + reach; ++x) {
      int inside = 0, other = 0;
      for (int j = 0; j < kDense; ++j) {
        for (int i = 0; i < kDense; ++i) {
          const Eigen::Vector2d sub(x + (i + 0.5) / kDense - 0.5, y + (j + 0.5) / kDense - 0.5);
          const SurfaceHit hit = renderer.Intersect(renderer.PixelRay(sub), 0, 1e9, HandState());
          inside += hit.valid && hit.material == matte + 1;
          other += !hit.valid || (hit.material != 0 && hit.material != matte + 1);
        }
      }
      const double truth = inside / double(kDense * kDense);
      if (other > 0 || truth <= 0.02 || truth >= 0.98) continue;
      EXPECT_TRUE(renderer.IsEdgePixel(x, y)) << x << "," << y;
      const double coverage = image.at(x, y, 0) / full;
      EXPECT_NEAR(coverage, truth, kMaxCoverage) << x << "," << y;
      sum_err += std::abs(coverage - truth);
      const SurfaceHit centre =
          renderer.Intersect(renderer.PixelRay(Eigen::Vector2d(x, y)), 0, 1e9, HandState());
      aliased_err += std::abs((centre.material == matte + 1 ? 1.0 : 0.0) - truth);
      ++edges;
    }
  }
  ASSERT_GT(edges, 20);
  EXPECT_LT(sum_err / edges, kMeanCoverage) << aliased_err / edges;
  EXPECT_LT(sum_err, 0.25 * aliased_err);  // far better than one ray per pixel
}

TEST(Render, SameSeedSameFramesAnyThreads) {
  const Scene scene = SmallScene();
  const SyntheticCapture a(scene, 4, 11), b(scene, 4, 11), c(scene, 4, 12);
  const std::vector<Frame> serial = a.RenderFrames(0, 4, 1);
  const std::vector<Frame> parallel = b.RenderFrames(0, 4, 2);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(serial[i].pixels, parallel[i].pixels);
  EXPECT_NE(serial[0].pixels, c.RenderFrame(0).pixels);
}

TEST(Render, HandOccludesItsSphere) {
  Scene scene = SmallScene();
  scene.nuisances.hand_probability = 0.5;
  const SyntheticCapture capture(scene, 20, 5);
  int occluded = 0;
  for (int frame = 0; frame < 20; ++frame) {
    const FrameTruth t = capture.FrameTruthOf(frame);
    if (!t.hand_active) continue;
    occluded += t.spheres[t.hand_sphere].hand_occluded > 0.0;
  }
  EXPECT_GT(occluded, 0);
  scene.nuisances.hand = false;
  const SyntheticCapture none(scene, 20, 5);
  for (int frame = 0; frame < 20; ++frame) EXPECT_FALSE(none.FrameTruthOf(frame).hand_active);
}

// Each renderer nuisance changes the image when switched off.
TEST(Render, EachNuisanceIsSwitchable) {
  const Scene base = SmallScene();
  const PlanarImage reference = SyntheticCapture(base, 2, 1).RenderRadiance(1);
  const std::vector<std::pair<const char*, bool Nuisances::*>> switches = {
      {"distortion", &Nuisances::distortion}, {"shadows", &Nuisances::shadows},
      {"ambient", &Nuisances::ambient},       {"environment", &Nuisances::environment},
      {"spot_cone", &Nuisances::spot_cone},   {"motion_blur", &Nuisances::motion_blur},
      {"texture", &Nuisances::texture},       {"emitter_visible", &Nuisances::emitter_visible}};
  for (const auto& [name, field] : switches) {
    Scene s = base;
    s.nuisances.*field = false;
    const PlanarImage off = SyntheticCapture(s, 2, 1).RenderRadiance(1);
    EXPECT_NE(off.data(), reference.data()) << name;
  }
  Scene s = base;
  s.nuisances.environment = false;
  s.nuisances.ambient = false;
  s.nuisances.emitter_visible = false;
  const PlanarImage dark = SyntheticCapture(s, 2, 1).RenderRadiance(1);
  // With no environment, escaping rays are black.
  EXPECT_EQ(dark.at(80, 0, 0), 0.0f);
}

TEST(Truth, TableAndSpheresAreConsistent) {
  const Scene scene = SmallScene();
  const Renderer renderer(scene);
  const SceneTruth t = ComputeSceneTruth(renderer);
  for (const SphereTruth& s : t.spheres) {
    // The sphere's contact-free centre is at its radius above the table plane.
    EXPECT_NEAR(t.table_normal_in_cam.dot(s.center_in_cam) + t.table_d_in_cam,
                s.center_in_table.z(), 1e-12);
  }
  // Depth of a table pixel agrees with the plane.
  const Eigen::Vector3d ray = PixelToRay(renderer.camera(), Eigen::Vector2d(80, 110)).dir_in_cam;
  const double z = renderer.depth().at(80, 110, 0);
  const Eigen::Vector3d p = ray / ray.z() * z;
  EXPECT_NEAR(t.table_normal_in_cam.dot(p) + t.table_d_in_cam, 0.0, 1e-6);
}

}  // namespace
}  // namespace pif
