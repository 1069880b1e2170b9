#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pif/image.h"
#include "pif/util/progress.h"
#include "pif/util/random.h"
#include "pif/util/status.h"

namespace pif {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    EXPECT_NE(x, c.Normal());
  }
}

TEST(Rng, NormalMomentsMatch) {
  // 1e5 samples: the sample mean's standard error is 3.2e-3, so 0.02 is > 6 sigma.
  constexpr double kMomentTol = 0.02;
  Rng rng(7);
  double sum = 0, sum2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal(2.0, 3.0);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 2.0, kMomentTol * 3.0);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 3.0, kMomentTol * 3.0);
}

TEST(Rng, PoissonMeanAndVarianceEqualLambda) {
  constexpr double kRelTol = 0.03;  // 1e5 samples: relative standard error of the variance ~0.5 %
  for (double lambda : {0.5, 10.0, 200.0}) {
    Rng rng(11);
    double sum = 0, sum2 = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
      const double k = static_cast<double>(rng.Poisson(lambda));
      sum += k;
      sum2 += k * k;
    }
    const double mean = sum / n;
    EXPECT_NEAR(mean, lambda, kRelTol * lambda) << lambda;
    EXPECT_NEAR(sum2 / n - mean * mean, lambda, kRelTol * lambda + 0.01) << lambda;
  }
  Rng rng(1);
  EXPECT_EQ(rng.Poisson(0.0), 0);
  EXPECT_EQ(rng.Poisson(-1.0), 0);
}

TEST(Rng, UniformInRange) {
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.Uniform(-2.0, 5.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 5.0);
  }
}

TEST(PlanarImage, LayoutIsPlanarRowMajor) {
  PlanarImage img(3, 2, 4, 1.5f);
  EXPECT_EQ(img.plane_size(), 6u);
  EXPECT_EQ(img.data().size(), 24u);
  img.at(2, 1, 3) = 7.0f;
  EXPECT_EQ(img.data()[3 * 6 + 1 * 3 + 2], 7.0f);
  EXPECT_EQ(img.at(0, 0, 0), 1.5f);
  EXPECT_THROW(PlanarImage(-1, 2, 1), std::invalid_argument);
}

TEST(ShMaps, IndexingFollowsThePaper) {
  EXPECT_EQ(ShIndex(0, 0), 0);
  EXPECT_EQ(ShIndex(1, -1), 1);
  EXPECT_EQ(ShIndex(1, 1), 3);
  EXPECT_EQ(ShIndex(4, 4), 24);
  EXPECT_EQ(ShCount(4), 25);
  ShMaps maps(4, 3, 3, 2);
  EXPECT_EQ(maps.coeffs.planes(), 27);
  maps.map(2, 8)[5] = 1.0f;
  EXPECT_EQ(maps.coeffs.plane(26)[5], 1.0f);
}

TEST(Status, ExitCodes) {
  EXPECT_EQ(Status::Ok().exit_code(), 0);
  EXPECT_EQ(Status::InvalidInput("x").exit_code(), 2);
  EXPECT_EQ(Status::NotFound("x").exit_code(), 2);
  EXPECT_EQ(Status::IoError("x").exit_code(), 1);
  EXPECT_EQ(Status::DeviceError("x").exit_code(), 1);
}

TEST(ProgressReporter, QuietAndNonTtyDrawNothing) {
  FILE* f = std::tmpfile();
  {
    ProgressReporter quiet("job", 10, /*quiet=*/true, f, /*force=*/true);
    quiet.Update(5);
    ProgressReporter not_tty("job", 10, /*quiet=*/false, f);  // a tmpfile is not a TTY
    EXPECT_FALSE(not_tty.enabled());
    not_tty.Update(5);
  }
  EXPECT_EQ(std::ftell(f), 0);
  std::fclose(f);
}

TEST(ProgressReporter, ForcedLineShowsCountsAndFinishes) {
  FILE* f = std::tmpfile();
  {
    ProgressReporter p("fit", 4, false, f, true);
    p.Update(1);
    EXPECT_NE(p.Line().find("fit  1/4 (25%)"), std::string::npos) << p.Line();
    p.Update(10);  // clamps at total
    EXPECT_NE(p.Line().find("4/4 (100%)"), std::string::npos) << p.Line();
  }
  std::rewind(f);
  char buf[512] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  EXPECT_GT(n, 0u);
  EXPECT_EQ(buf[n - 1], '\n');
  std::fclose(f);
}

}  // namespace
}  // namespace pif
