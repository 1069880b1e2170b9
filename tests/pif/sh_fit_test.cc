// Tests of the SH fitter on hard cases: degenerate light layouts, hemisphere-only and clustered
// lights, masks (NaN/Inf, saturation), black/constant/HDR pixels, 8-bit quantisation.
#include "pif/sh_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "pif/sh.h"
#include "pif/sph_grid.h"
#include "pif/util/random.h"
#include "pif/util/status.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExactTol = 1e-9;  // noise-free band-limited data, cond <= 1e3: rounding only

// Fibonacci-spiral directions with polar angle in [theta0, theta1] (radians), light frame.
std::vector<Eigen::Vector3d> Dome(int n, double theta0, double theta1) {
  std::vector<Eigen::Vector3d> d;
  const double z0 = std::cos(theta0), z1 = std::cos(theta1);
  for (int i = 0; i < n; ++i) {
    const double z = z0 + (z1 - z0) * (i + 0.5) / n;
    const double phi = i * kPi * (3.0 - std::sqrt(5.0));
    const double s = std::sqrt(1.0 - z * z);
    d.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
  }
  return d;
}

std::vector<Eigen::Vector3d> Ring(int n, double theta, double phase = 0.0) {
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) d.push_back(ShDirection(theta, phase + 2.0 * kPi * i / n));
  return d;
}

double Lambert(const Eigen::Vector3d& l, const Eigen::Vector3d& normal, double albedo) {
  return albedo * std::max(0.0, l.dot(normal));
}

// Radiance predicted by coefficients u (basis of the fitter) at direction l.
double Predict(const ShFitter& f, const Eigen::VectorXd& u, const Eigen::Vector3d& l) {
  const int lmax = f.summary().lmax;
  Eigen::VectorXd y(ShCount(lmax));
  EvalSh(lmax, l, y.data());
  return LightVectorInBasis(f.summary().basis, lmax, y).dot(u);
}

Eigen::VectorXd FitOne(const ShFitter& f, const Eigen::VectorXd& samples) {
  Eigen::MatrixXd c;
  f.FitPixel(samples, &c);
  return c.col(0);
}

TEST(ShFitOptions, CheckNamesTheRule) {
  std::string why;
  ShFitOptions o;
  EXPECT_TRUE(o.Check(&why));
  o.lmax = 31;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("lmax"), std::string::npos);
  o = ShFitOptions();
  o.lambda = -1.0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("lambda"), std::string::npos);
  o = ShFitOptions();
  o.saturation_level = 0.0;
  o.black_level = 1.0;
  EXPECT_FALSE(o.Check(&why));
  o = ShFitOptions();
  o.threads = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW(ShFitter(Dome(30, 0, kPi), o), std::invalid_argument);
  EXPECT_THROW(ShFitter({}, ShFitOptions()), std::invalid_argument);
  EXPECT_THROW(ShFitter({Eigen::Vector3d(0, 0, 0)}, ShFitOptions()), std::invalid_argument);
}

TEST(ShFit, HemisphereBasisIsOrthonormalOnTheUpperHemisphere) {
  for (int lmax : {2, 4, 6}) {
    const Eigen::MatrixXd t = ShFromBasis(ShBasisKind::kHemisphereSh, lmax);
    std::vector<double> z, wz;
    GaussLegendreNodes(lmax + 2, 0.0, 1.0, &z, &wz);
    const int n_phi = 2 * lmax + 3;
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(t.cols(), t.cols());
    for (size_t i = 0; i < z.size(); ++i)
      for (int j = 0; j < n_phi; ++j) {
        const Eigen::Vector3d d(std::sqrt(1 - z[i] * z[i]) * std::cos(2 * kPi * j / n_phi),
                                std::sqrt(1 - z[i] * z[i]) * std::sin(2 * kPi * j / n_phi), z[i]);
        Eigen::VectorXd y(ShCount(lmax));
        EvalSh(lmax, d, y.data());
        const Eigen::VectorXd b = t.transpose() * y;
        gram += wz[i] * (2 * kPi / n_phi) * b * b.transpose();
      }
    constexpr double kHemiGramTol = 1e-9;  // QR on a cond ~1e4 (L=6) system
    EXPECT_LT((gram - Eigen::MatrixXd::Identity(t.cols(), t.cols())).cwiseAbs().maxCoeff(),
              kHemiGramTol)
        << lmax;
  }
}

TEST(ShFit, RecoversBandLimitedFunctionsAndMatchesGridProjection) {
  Rng rng(31);
  ShFitOptions o;
  o.basis = ShFitBasis::kSh;
  const int k = ShCount(o.lmax);
  Eigen::VectorXd c(k);
  for (int i = 0; i < k; ++i) c[i] = rng.Normal();
  const SphGrid grid = MakeSphGrid(15, 20);
  const ShFitter fit(grid.dirs, o);
  ASSERT_TRUE(fit.usable());
  EXPECT_EQ(fit.summary().rank, k);
  EXPECT_FALSE(fit.summary().lambda_raised);
  const Eigen::VectorXd f = ShBasisMatrix(o.lmax, grid.dirs) * c;
  EXPECT_LT((FitOne(fit, f) - c).cwiseAbs().maxCoeff(), kExactTol);
  EXPECT_LT((ProjectOnGrid(grid, o.lmax, f) - c).cwiseAbs().maxCoeff(), kExactTol);
}

TEST(ShFit, HemisphereFitEqualsShFitButStaysBounded) {
  // Same span, so the same LS prediction; the hemisphere coefficients are bounded by Parseval.
  const std::vector<Eigen::Vector3d> dome = Dome(120, 10 * kPi / 180, 80 * kPi / 180);
  ShFitOptions sh, hemi;
  sh.basis = ShFitBasis::kSh;
  sh.max_condition = 0.0;
  hemi.max_condition = 0.0;
  const ShFitter fs(dome, sh), fh(dome, hemi);
  ASSERT_EQ(fh.summary().basis, ShBasisKind::kHemisphereSh);
  EXPECT_GT(fs.summary().condition, 100.0 * fh.summary().condition);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.4, -0.3, 0.8).normalized();
  Eigen::VectorXd f(dome.size());
  for (size_t i = 0; i < dome.size(); ++i) f[i] = Lambert(dome[i], normal, 0.7);
  const Eigen::VectorXd us = FitOne(fs, f), uh = FitOne(fh, f);
  for (const Eigen::Vector3d& l : Dome(50, 15 * kPi / 180, 75 * kPi / 180))
    EXPECT_NEAR(Predict(fs, us, l), Predict(fh, uh, l), 1e-9);
  EXPECT_LT(uh.cwiseAbs().maxCoeff(), 3.0 * f.maxCoeff());
  EXPECT_GT(us.cwiseAbs().maxCoeff(), uh.cwiseAbs().maxCoeff());
}

TEST(ShFit, OneRingIsRankNineOfTwentyFive) {
  const ShFitter fit(Ring(30, 1.0), ShFitOptions());
  EXPECT_FALSE(fit.usable());
  EXPECT_EQ(fit.summary().rank, 9);
  EXPECT_NE(fit.summary().message.find("rank 9 of 25"), std::string::npos);
  EXPECT_NE(fit.summary().BriefReport().find("NOT USABLE"), std::string::npos);
  Eigen::MatrixXd c;
  EXPECT_THROW(fit.FitPixel(Eigen::MatrixXd::Ones(30, 1), &c), std::logic_error);
  // A great-circle arc (the light swept overhead) is just as deficient.
  std::vector<Eigen::Vector3d> arc;
  for (int i = 0; i < 40; ++i) arc.push_back(ShDirection(-1.2 + 2.4 * i / 39.0, 0.3));
  for (Eigen::Vector3d& d : arc) d = d.normalized();
  EXPECT_EQ(ShFitter(arc, ShFitOptions()).summary().rank, 9);
}

TEST(ShFit, TwoRingsAreRankSixteen) {
  std::vector<Eigen::Vector3d> d = Ring(24, 0.5);
  for (const Eigen::Vector3d& v : Ring(24, 1.1, 0.1)) d.push_back(v);
  const ShFitter fit(d, ShFitOptions());
  EXPECT_FALSE(fit.usable());
  EXPECT_EQ(fit.summary().rank, 16);
}

TEST(ShFit, FewerLightsThanCoefficients) {
  const std::vector<Eigen::Vector3d> d = Dome(10, 0.2, 1.3);
  const ShFitter strict(d, ShFitOptions());
  EXPECT_FALSE(strict.usable());
  EXPECT_EQ(strict.summary().rank, 10);
  EXPECT_LE(strict.summary().supported_lmax, 2);
  ShFitOptions allow;
  allow.allow_rank_deficient = true;
  const ShFitter fit(d, allow);
  ASSERT_TRUE(fit.usable());
  Eigen::VectorXd f(d.size());
  const Eigen::Vector3d normal(0, 0, 1);
  for (size_t i = 0; i < d.size(); ++i) f[i] = Lambert(d[i], normal, 0.5);
  const Eigen::VectorXd u = FitOne(fit, f);
  ASSERT_TRUE(u.allFinite());
  EXPECT_LT(u.cwiseAbs().maxCoeff(), 3.0 * f.maxCoeff());
  constexpr double kUnderdeterminedFitTol = 0.05;  // regularised: close to, not on, the data
  for (size_t i = 0; i < d.size(); ++i)
    EXPECT_NEAR(Predict(fit, u, d[i]), f[i], kUnderdeterminedFitTol);
}

TEST(ShFit, ClusteredHandheldLightsGiveBoundedCoefficients) {
  // 60 lights in a 25-degree cone around a tilted axis, Lambertian pixels with 1/255 noise.
  Rng rng(33);
  const Eigen::Vector3d axis = ShDirection(0.6, 0.5);
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector3d> d;
  const double cone = 25 * kPi / 180;
  for (int i = 0; i < 60; ++i) {
    const double a = cone * std::sqrt(rng.Uniform()), b = rng.Uniform(0, 2 * kPi);
    d.push_back(std::cos(a) * axis + std::sin(a) * (std::cos(b) * e1 + std::sin(b) * e2));
  }
  ShFitOptions plain;
  plain.max_condition = 0.0;
  const ShFitter raw(d, plain), fit(d, ShFitOptions());
  ASSERT_TRUE(fit.usable());
  EXPECT_TRUE(fit.summary().lambda_raised);
  EXPECT_LE(fit.summary().condition_regularized, 1.01e3);
  EXPECT_GT(raw.summary().condition, 1e4);
  double worst = 0.0, raw_worst = 0.0, rms = 0.0;
  int count = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d normal = ShDirection(0.7 * std::sqrt(rng.Uniform()), rng.Uniform(0, 6.3));
    Eigen::VectorXd f(d.size());
    for (size_t i = 0; i < d.size(); ++i)
      f[i] = Lambert(d[i], normal, 0.8) + rng.Normal(0, 1 / 255.0);
    const Eigen::VectorXd u = FitOne(fit, f);
    worst = std::max(worst, u.cwiseAbs().maxCoeff() / f.maxCoeff());
    raw_worst = std::max(raw_worst, FitOne(raw, f).cwiseAbs().maxCoeff() / f.maxCoeff());
    for (size_t i = 0; i < d.size(); ++i) {
      const double e = Predict(fit, u, d[i]) - Lambert(d[i], normal, 0.8);
      rms += e * e;
      ++count;
    }
  }
  rms = std::sqrt(rms / count);
  EXPECT_LT(worst, 3.0);                       // bounded: |u| <= 3 max f (sh-numerics.md §6.5)
  EXPECT_GT(raw_worst, 10.0);                  // the unconditioned fit explodes
  constexpr double kInConeRmsTol = 3.0 / 255;  // noise 1/255; bias of the regularisation
  EXPECT_LT(rms, kInConeRmsTol);
}

TEST(ShFit, DuplicateDirectionsAreHarmless) {
  std::vector<Eigen::Vector3d> d = Dome(49, 0.1, 1.4);
  for (int i = 0; i < 10; ++i) d.push_back(d[3 * i]);
  d.push_back(d[0]);
  d.push_back(d[0]);
  const ShFitter fit(d, ShFitOptions());
  ASSERT_TRUE(fit.usable());
  EXPECT_EQ(fit.summary().rank, 25);
  EXPECT_TRUE(fit.weights().allFinite());
  EXPECT_GT(fit.weights().minCoeff(), 0.0);
  // Band-limited data is still recovered exactly.
  Rng rng(34);
  Eigen::VectorXd u(25);
  for (int i = 0; i < 25; ++i) u[i] = rng.Normal();
  Eigen::VectorXd f(d.size());
  for (size_t i = 0; i < d.size(); ++i) f[i] = Predict(fit, u, d[i]);
  EXPECT_LT((FitOne(fit, f) - u).cwiseAbs().maxCoeff(), kExactTol);
}

// An image set of w x h RGB pixels under `dirs`: pixel (x, y) is Lambertian with a normal and
// albedo varying over the image.
std::vector<PlanarImage> LambertImages(const std::vector<Eigen::Vector3d>& dirs, int w, int h,
                                       uint64_t seed, double noise = 0.0) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> albedo;
  for (int p = 0; p < w * h; ++p) {
    normals.push_back(ShDirection(0.8 * std::sqrt(rng.Uniform()), rng.Uniform(0, 2 * kPi)));
    albedo.push_back(rng.Uniform(0.2, 0.9));
  }
  std::vector<PlanarImage> imgs;
  for (const Eigen::Vector3d& l : dirs) {
    PlanarImage img(w, h, 3);
    for (int p = 0; p < w * h; ++p)
      for (int c = 0; c < 3; ++c)
        img.plane(c)[p] = static_cast<float>(Lambert(l, normals[p], albedo[p] * (0.8 + 0.1 * c)) +
                                             (noise > 0 ? rng.Normal(0, noise) : 0.0));
    imgs.push_back(std::move(img));
  }
  return imgs;
}

std::vector<const PlanarImage*> Ptrs(const std::vector<PlanarImage>& v) {
  std::vector<const PlanarImage*> p;
  for (const PlanarImage& i : v) p.push_back(&i);
  return p;
}

TEST(ShFitMaps, NonFiniteSamplesAreMaskedAndCounted) {
  const std::vector<Eigen::Vector3d> d = Dome(49, 0.1, 1.4);
  std::vector<PlanarImage> imgs = LambertImages(d, 8, 4, 35);
  std::vector<PlanarImage> clean = imgs;
  imgs[5].at(2, 1, 0) = std::numeric_limits<float>::quiet_NaN();
  imgs[9].at(6, 3, 2) = std::numeric_limits<float>::infinity();
  ShFitSummary s;
  ShMaps maps;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), ShFitOptions(), &maps, &s).ok());
  ShMaps ref;
  ASSERT_TRUE(FitShMaps(d, Ptrs(clean), ShFitOptions(), &ref, nullptr).ok());
  EXPECT_EQ(s.nonfinite_samples, 2);
  EXPECT_EQ(s.masked_pixels, 2);
  EXPECT_EQ(s.pixels, 32);
  for (float v : maps.coeffs.data()) ASSERT_TRUE(std::isfinite(v));
  // Masking one of 49 samples changes the fit a little, not wildly.
  constexpr double kOneMaskedSampleTol = 0.05;  // Lambert lobe, one of 49 samples removed
  for (int k = 0; k < 25; ++k)
    EXPECT_NEAR(maps.map(0, k)[1 * 8 + 2], ref.map(0, k)[1 * 8 + 2], kOneMaskedSampleTol);
  // Unmasked pixels are bit-identical to the clean fit.
  EXPECT_EQ(maps.map(1, 3)[0], ref.map(1, 3)[0]);
}

TEST(ShFitMaps, BlackConstantAndHdrPixels) {
  const std::vector<Eigen::Vector3d> d = Dome(49, 0.1, 1.4);
  std::vector<PlanarImage> imgs = LambertImages(d, 4, 1, 36);
  for (size_t i = 0; i < d.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      imgs[i].at(0, 0, c) = 0.0f;                        // black
      imgs[i].at(1, 0, c) = 0.25f;                       // constant
      imgs[i].at(3, 0, c) = 1e4f * imgs[i].at(2, 0, c);  // HDR: x(2) spans 1e-4..1 below
      imgs[i].at(2, 0, c) = 1e-4f * imgs[i].at(2, 0, c);
    }
  }
  ShFitSummary s;
  ShMaps maps;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), ShFitOptions(), &maps, &s).ok());
  const ShFitter fit(d, ShFitOptions());
  for (int k = 0; k < 25; ++k) EXPECT_EQ(maps.map(0, k)[0], 0.0f);
  Eigen::VectorXd u(25), hi(25), lo(25);
  for (int k = 0; k < 25; ++k) {
    u[k] = maps.map(1, k)[1];
    lo[k] = maps.map(1, k)[2];
    hi[k] = maps.map(1, k)[3];
  }
  constexpr double kFloatStorageTol = 1e-6;  // coefficient maps are float
  for (const Eigen::Vector3d& l : d) EXPECT_NEAR(Predict(fit, u, l), 0.25, kFloatStorageTol);
  // Linearity across 8 decades: lo * 1e8 == hi to float precision.
  EXPECT_LT((lo * 1e8 - hi).cwiseAbs().maxCoeff(), kFloatStorageTol * hi.cwiseAbs().maxCoeff());
  EXPECT_EQ(s.masked_pixels, 0);
}

TEST(ShFitMaps, SaturatedSamplesAreMaskedPerPixel) {
  // A glossy pixel clipped at 1.0: masking the clipped samples keeps the fit of the rest honest.
  const std::vector<Eigen::Vector3d> d = Dome(80, 0.1, 1.4);
  const Eigen::Vector3d normal(0, 0, 1);
  auto truth = [&](const Eigen::Vector3d& l) { return 1.6 * std::max(0.0, l.dot(normal)); };
  PlanarImage proto(1, 1, 1);
  std::vector<PlanarImage> imgs(d.size(), proto);
  for (size_t i = 0; i < d.size(); ++i) imgs[i].at(0, 0, 0) = std::min(1.0f, float(truth(d[i])));
  ShFitOptions o;
  o.saturation_level = 1.0;
  ShFitSummary s;
  ShMaps masked;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), o, &masked, &s).ok());
  ShMaps clipped;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), ShFitOptions(), &clipped, nullptr).ok());
  EXPECT_GT(s.clipped_samples, 5);
  EXPECT_EQ(s.masked_pixels, 1);
  const ShFitter fit(d, o);
  Eigen::VectorXd um(25), uc(25);
  for (int k = 0; k < 25; ++k) {
    um[k] = masked.map(0, k)[0];
    uc[k] = clipped.map(0, k)[0];
  }
  double em = 0, ec = 0;
  for (const Eigen::Vector3d& l : d) {
    if (truth(l) >= 1.0) continue;
    em = std::max(em, std::abs(Predict(fit, um, l) - truth(l)));
    ec = std::max(ec, std::abs(Predict(fit, uc, l) - truth(l)));
  }
  EXPECT_LT(em, ec);
}

TEST(ShFitMaps, HeavilyClippedPixelStaysBrightAndBounded) {
  // A bright Lambertian pixel (peak 3) clipped at 1 on most lights: the 10 kept grazing samples
  // are rank deficient. The fallback λ keeps the highlight bright where samples were clipped;
  // the minimum-norm solution would pull it towards 0 (measured mean 0.17, minimum -0.36).
  const std::vector<Eigen::Vector3d> d = Dome(49, 0.1, 1.4);
  auto truth = [](const Eigen::Vector3d& l) { return 3.0 * std::max(0.0, l.z()); };
  std::vector<PlanarImage> imgs(d.size(), PlanarImage(1, 1, 1));
  for (size_t i = 0; i < d.size(); ++i) imgs[i].at(0, 0, 0) = std::min(1.0f, float(truth(d[i])));
  auto masked_mean = [&](double fallback, double* biggest, ShFitSummary* s) {
    ShFitOptions o;
    o.saturation_level = 1.0;
    o.masked_fallback_lambda = fallback;
    ShMaps maps;
    EXPECT_TRUE(FitShMaps(d, Ptrs(imgs), o, &maps, s).ok());
    const ShFitter fit(d, o);
    Eigen::VectorXd u(25);
    for (int k = 0; k < 25; ++k) u[k] = maps.map(0, k)[0];
    *biggest = u.cwiseAbs().maxCoeff();
    double sum = 0.0;
    int n = 0;
    for (const Eigen::Vector3d& l : d)
      if (truth(l) >= 1.0) sum += Predict(fit, u, l), ++n;
    return sum / n;
  };
  ShFitSummary s;
  double biggest = 0.0, biggest_min_norm = 0.0;
  const double bright = masked_mean(1e-4, &biggest, &s);
  const double min_norm = masked_mean(0.0, &biggest_min_norm, &s);
  EXPECT_EQ(s.deficient_pixels, 1);
  EXPECT_GT(bright, 1.0);         // clipped samples were >= 1
  EXPECT_LT(min_norm, 0.5);       // what the fallback avoids
  EXPECT_LT(biggest, 3.0 * 3.0);  // |u| <= 3 max f (peak 3)
  ShFitOptions bad;
  bad.masked_fallback_lambda = -1.0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
}

TEST(ShFitMaps, ThreadsGiveIdenticalMaps) {
  const std::vector<Eigen::Vector3d> d = Dome(49, 0.1, 1.4);
  std::vector<PlanarImage> imgs = LambertImages(d, 16, 9, 37);
  imgs[3].at(5, 5, 1) = std::numeric_limits<float>::quiet_NaN();
  ShFitOptions one, two;
  one.threads = 1;
  two.threads = 2;
  ShMaps a;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), one, &a, nullptr).ok());
  ShMaps b;
  ASSERT_TRUE(FitShMaps(d, Ptrs(imgs), two, &b, nullptr).ok());
  EXPECT_EQ(a.coeffs.data(), b.coeffs.data());
  EXPECT_EQ(a.basis, ShBasisKind::kHemisphereSh);
  std::vector<PlanarImage> wrong = imgs;
  wrong[2] = PlanarImage(3, 3, 3);
  ShMaps none;
  EXPECT_EQ(FitShMaps(d, Ptrs(wrong), one, &none, nullptr).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(FitShMaps(Ring(49, 1.0), Ptrs(imgs), one, &none, nullptr).code(),
            StatusCode::kInvalidInput);
}

// Quantises each coefficient map to 8 bits over its [min, max] range (per-plane scaling).
void Quantise8(ShMaps* maps) {
  for (int p = 0; p < maps->coeffs.planes(); ++p) {
    float* m = maps->coeffs.plane(p);
    const size_t n = maps->coeffs.plane_size();
    const float lo = *std::min_element(m, m + n), hi = *std::max_element(m, m + n);
    const float step = hi > lo ? (hi - lo) / 255.0f : 1.0f;
    for (size_t i = 0; i < n; ++i) m[i] = lo + step * std::round((m[i] - lo) / step);
  }
}

// RMS error (8-bit levels) of maps against the Lambert truth on held-out lights in the band.
double HeldOutRms(const ShMaps& maps, const std::vector<Eigen::Vector3d>& lights,
                  const std::vector<PlanarImage>& truth) {
  double sum = 0.0;
  int64_t n = 0;
  const Eigen::MatrixXd t = ShFromBasis(maps.basis, maps.lmax);
  for (size_t i = 0; i < lights.size(); ++i) {
    Eigen::VectorXd y(maps.coeff_count());
    EvalSh(maps.lmax, lights[i], y.data());
    const Eigen::VectorXd yb = t.transpose() * y;
    for (size_t p = 0; p < maps.coeffs.plane_size(); ++p) {
      double v = 0.0;
      for (int k = 0; k < maps.coeff_count(); ++k) v += yb[k] * maps.map(0, k)[p];
      const double e = 255.0 * (v - truth[i].plane(0)[p]);
      sum += e * e;
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

TEST(ShFitMaps, EightBitQuantisationOfHemisphereFitCostsLittle) {
  const double lo = 10 * kPi / 180, hi = 80 * kPi / 180;
  const std::vector<Eigen::Vector3d> d = Dome(150, lo, hi);
  const std::vector<Eigen::Vector3d> held = Dome(40, lo + 0.02, hi - 0.02);
  const std::vector<PlanarImage> photos = LambertImages(d, 20, 10, 38, 1.0 / 255);
  const std::vector<PlanarImage> truth = LambertImages(held, 20, 10, 38);
  auto ratio = [&](ShFitOptions o) {
    ShMaps maps;
    EXPECT_TRUE(FitShMaps(d, Ptrs(photos), o, &maps, nullptr).ok());
    const double e = HeldOutRms(maps, held, truth);
    Quantise8(&maps);
    return HeldOutRms(maps, held, truth) / e;
  };
  ShFitOptions hemi;  // default: hemisphere-orthonormal basis
  ShFitOptions plain;
  plain.basis = ShFitBasis::kSh;
  plain.max_condition = 0.0;
  const double hemi_ratio = ratio(hemi), plain_ratio = ratio(plain);
  EXPECT_LT(hemi_ratio, 1.2);  // the bound
  EXPECT_GT(plain_ratio, hemi_ratio);
  RecordProperty("q8_ratio_hemisphere", std::to_string(hemi_ratio));
  RecordProperty("q8_ratio_plain_sh", std::to_string(plain_ratio));
}

}  // namespace
}  // namespace pif
