// The lane logarithm and exponential (core/lane_math.hpp) against the C
// library, which is correctly rounded or within an ulp: within a few units in
// the last place over the ranges the superquadric gauges use, exact at the
// points the gauges rely on (log 1 = 0, exp 0 = 1), and the edges of the
// stated range (zero and subnormal arguments, underflow).
#include "core/lane_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/rng.hpp"

namespace demix {
namespace {

// Units in the last place between a and b, relative to b's magnitude.
double ulps(double a, double b) {
  if (a == b) return 0;
  return std::fabs(a - b) / (std::numeric_limits<double>::epsilon() * std::fabs(b));
}

Lanes fill(Rng& rng, double lo, double hi, bool log_uniform) {
  return Lanes(
      [&](auto) { return log_uniform ? std::exp(rng.uniform(std::log(lo), std::log(hi))) : rng.uniform(lo, hi); });
}

TEST(LaneMath, LogIsWithinAFewUlpsOfTheLibrary) {
  Rng rng(11);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    // Over 600 decades, and near 1 where log x ~ x - 1 is small.
    const Lanes x = k % 2 ? fill(rng, 1e-300, 1e300, true) : fill(rng, 0.9, 1.1, false);
    const Lanes y = lane_log(x);
    for (std::size_t l = 0; l < kLanes; ++l) worst = std::max(worst, ulps(y[l], std::log(double(x[l]))));
  }
  EXPECT_LT(worst, 4.0);
  RecordProperty("worst_ulps", std::to_string(worst));
}

TEST(LaneMath, ExpIsWithinAFewUlpsOfTheLibrary) {
  Rng rng(12);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const Lanes y = k % 2 ? fill(rng, -700, 700, false) : fill(rng, -1, 1, false);
    const Lanes e = lane_exp(y);
    for (std::size_t l = 0; l < kLanes; ++l) worst = std::max(worst, ulps(e[l], std::exp(double(y[l]))));
  }
  EXPECT_LT(worst, 4.0);
}

TEST(LaneMath, PowersOfTheUnitIntervalAsTheGaugesTakeThem) {
  Rng rng(13);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const Lanes t = fill(rng, 1e-12, 1, true);
    const Lanes p = fill(rng, 1.05, 20, false);  // q = n / (n - 1) for n = 20 up to n itself
    const Lanes w = lane_pow_unit(t, p);
    for (std::size_t l = 0; l < kLanes; ++l) {
      // y = p log t is rounded before the exponential: its absolute error,
      // an ulp of |y|, is a relative error of the power. So the bound grows
      // with |y| (up to 550 here, where t^p is 1e-240 and adds nothing to a
      // gauge's sum of powers, which is at least 1).
      const double y = double(p[l]) * std::log(double(t[l]));
      worst = std::max(worst, ulps(w[l], std::pow(double(t[l]), double(p[l]))) / (1 + std::fabs(y)));
    }
  }
  EXPECT_LT(worst, 4.0);
}

// The series the superquadric lanes take a trial point's powers by
// (growth_lanes.cpp): from t_0^e, the power at t = t_0 (1 + d) within a few
// ulps of the library's pow, over the bounds the lanes use (exponents n - 2
// for n from 2 to 20, the superquadrics' range, with |d| within
// binomial9_reach and nine terms; roots 1/n within kBinomial6RootReach and
// six terms), and at the bounds' edge.
TEST(LaneMath, BinomialSeriesGivesThePowerNearAKnownOne) {
  Rng rng(13);
  double worst_power = 0, worst_root = 0;
  int taken = 0;
  for (int k = 0; k < 40000; ++k) {
    const Lanes t0 = fill(rng, 0.01, 1.0, true);
    const Lanes n = fill(rng, 2.0, 20.0, false);
    const Lanes reach = binomial9_reach(n - 2);
    // The step, at the bound every fourth time, and then d as the lanes take
    // it from the two points.
    const bool edge = k % 4 == 0;
    const Lanes unit = edge ? Lanes([&](auto) { return rng.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0; })
                            : fill(rng, -1.0, 1.0, false);
    const Lanes t = t0 * (1 + unit * reach), d = (t - t0) / t0;
    const Lanes s0 = 1 + 2 * t0, s = s0 * (1 + unit * kBinomial6RootReach), ds = (s - s0) / s0;
    const Lanes by_power = BinomialSeries<9>::of(n - 2).minus_one(d);
    const Lanes by_root = BinomialSeries<6>::of(1 / n).minus_one(ds);
    for (std::size_t l = 0; l < kLanes; ++l) {
      if (!(std::fabs(double(d[l])) <= double(reach[l])) || !(std::fabs(double(ds[l])) <= kBinomial6RootReach))
        continue;  // rounded past the bound: the lanes take the exact power there
      ++taken;
      const double e = double(n[l]) - 2, h0 = std::pow(double(t0[l]), e);
      worst_power = std::max(worst_power, ulps(h0 + h0 * double(by_power[l]), std::pow(double(t[l]), e)));
      const double r0 = std::pow(double(s0[l]), 1 / double(n[l]));
      worst_root = std::max(worst_root, ulps(r0 + r0 * double(by_root[l]), std::pow(double(s[l]), 1 / double(n[l]))));
    }
  }
  EXPECT_GT(taken, 200000);
  EXPECT_LT(worst_power, 4.0);
  EXPECT_LT(worst_root, 4.0);
  RecordProperty("worst_ulps_power", std::to_string(worst_power));
  RecordProperty("worst_ulps_root", std::to_string(worst_root));
}

// Above the bound's exponents no d qualifies: the lanes take the exact power.
TEST(LaneMath, BinomialReachEndsWithTheSuperquadricsRange) {
  EXPECT_EQ(binomial9_reach(Lanes(9.0))[0], 0x1p-6);
  EXPECT_EQ(binomial9_reach(Lanes(9.5))[0], 0x1p-9);
  EXPECT_EQ(binomial9_reach(Lanes(18.0))[0], 0x1p-9);
  EXPECT_EQ(binomial9_reach(Lanes(18.5))[0], 0.0);
}

TEST(LaneMath, ExactPointsAndTheEdgesOfTheRange) {
  const Lanes one(1.0), zero(0.0);
  for (std::size_t l = 0; l < kLanes; ++l) {
    EXPECT_EQ(double(lane_log(one)[l]), 0.0);
    EXPECT_EQ(double(lane_exp(zero)[l]), 1.0);
    EXPECT_EQ(double(lane_pow_unit(one, Lanes(4.55))[l]), 1.0);
    EXPECT_EQ(double(lane_pow_unit(zero, Lanes(4.55))[l]), 0.0);
    EXPECT_EQ(double(lane_log(zero)[l]), -std::numeric_limits<double>::infinity());
    EXPECT_EQ(double(lane_log(Lanes(1e-310))[l]), -std::numeric_limits<double>::infinity());
    EXPECT_EQ(double(lane_exp(Lanes(-709.0))[l]), 0.0);
    EXPECT_EQ(double(lane_exp(Lanes(-std::numeric_limits<double>::infinity()))[l]), 0.0);
    EXPECT_NEAR(double(lane_exp(Lanes(-707.0))[l]) / std::exp(-707.0), 1.0, 1e-14);
    EXPECT_NEAR(double(lane_exp(Lanes(709.0))[l]) / std::exp(709.0), 1.0, 1e-14);
    EXPECT_TRUE(std::isnan(double(lane_exp(Lanes(std::nan("")))[l])));
  }
}

}  // namespace
}  // namespace demix
