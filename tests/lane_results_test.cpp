// LaneResults keeps the largest overlap ratio of the contacts stored on its
// lanes by comparing products, not quotients; the maximum must be that of the
// quotients, whichever lane and group the largest contact was in.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/rng.hpp"
#include "sim/lane_results.hpp"

namespace demix {
namespace {

TEST(LaneResults, LargestOverlapRatioOverEveryGroupAndLane) {
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    LaneResults<4 * kLanes> out;
    double expected = 0;
    for (std::size_t c = 0; c < 4 * kLanes; c += kLanes) {
      double overlap[kLanes], radius[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l) {
        // Radii over a factor of 10: a larger overlap often has the smaller ratio.
        radius[l] = rng.uniform(0.0005, 0.005);
        overlap[l] = rng.uniform(1e-7, 1e-4);
        expected = std::max(expected, overlap[l] / radius[l]);
      }
      out.store(c, ContactResultT<Lanes>{}, Lanes(overlap, stdx::element_aligned), Lanes(radius, stdx::element_aligned));
    }
    EXPECT_EQ(out.max_overlap_ratio(), expected) << "trial " << trial;
  }
}

TEST(LaneResults, NoContactsGiveZero) {
  LaneResults<kLanes> out;
  EXPECT_EQ(out.max_overlap_ratio(), 0.0);
}

}  // namespace
}  // namespace demix
