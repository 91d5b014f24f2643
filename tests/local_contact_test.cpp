// The contact's quantities in the first body's frame (shape/local_contact.hpp)
// on the SIMD lanes against the same template on one pair: the lanes must
// give the one-pair numbers to the bit (the settled beds' results do not
// move when a lane solution's contact is taken on the lanes), including
// zero gradients (no normal), opposite and equal gradients and equal gauges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/lanes.hpp"
#include "core/rng.hpp"
#include "shape/local_contact.hpp"

namespace demix::growth {
namespace {

struct OnePair {
  Vec3 b_centre, x, grad_a, grad_b;
  double value_a = 0, value_b = 0;
};

Vec3 random_vec(Rng& rng, double scale) { return Vec3{rng.normal(), rng.normal(), rng.normal()} * scale; }

OnePair random_pair(Rng& rng, int kind) {
  OnePair p;
  p.b_centre = random_vec(rng, 2.0);
  p.x = random_vec(rng, 0.7);
  p.value_a = rng.uniform(0.9, 1.1);
  p.value_b = kind == 1 ? p.value_a : rng.uniform(0.9, 1.1);  // equal gauges: std::max's tie
  p.grad_a = random_vec(rng, rng.uniform(0.1, 10.0));
  if (kind == 2)
    p.grad_b = p.grad_a * -rng.uniform(0.5, 2.0);  // opposite, as at a solution
  else if (kind == 3)
    p.grad_b = p.grad_a * std::ldexp(1.0, static_cast<int>(rng.uniform(-2, 3)));  // the same unit vector: a zero normal
  else
    p.grad_b = random_vec(rng, rng.uniform(0.1, 10.0));
  return p;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

TEST(LocalContact, LanesGiveTheOnePairNumbersToTheBit) {
  Rng rng(20261224);
  int compared = 0, zero_normals = 0;
  for (int batch = 0; batch < 4000; ++batch) {
    OnePair pairs[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) pairs[l] = random_pair(rng, static_cast<int>((batch + l) % 5));
    auto lanes_of = [&](auto get) { return Lanes([&](auto l) { return get(pairs[l]); }); };
    auto vec_lanes = [&](auto get) {
      return Vec3T<Lanes>{lanes_of([&](const OnePair& p) { return get(p).x; }),
                          lanes_of([&](const OnePair& p) { return get(p).y; }),
                          lanes_of([&](const OnePair& p) { return get(p).z; })};
    };
    const LocalContactT<Lanes> c = local_contact<Lanes>(
        vec_lanes([](const OnePair& p) { return p.b_centre; }), vec_lanes([](const OnePair& p) { return p.x; }),
        lanes_of([](const OnePair& p) { return p.value_a; }), lanes_of([](const OnePair& p) { return p.value_b; }),
        vec_lanes([](const OnePair& p) { return p.grad_a; }), vec_lanes([](const OnePair& p) { return p.grad_b; }));
    for (std::size_t l = 0; l < kLanes; ++l) {
      const OnePair& p = pairs[l];
      const LocalContactT<double> one =
          local_contact<double>(p.b_centre, p.x, p.value_a, p.value_b, p.grad_a, p.grad_b);
      auto at = [l](const Vec3T<Lanes>& v) { return Vec3{v.x[l], v.y[l], v.z[l]}; };
      ASSERT_TRUE(same_bits(at(c.normal), one.normal)) << batch << " " << l;
      ASSERT_TRUE(same_bits(c.sigma[l], one.sigma)) << batch << " " << l;
      ASSERT_TRUE(same_bits(at(c.pa), one.pa)) << batch << " " << l;
      ASSERT_TRUE(same_bits(at(c.pb), one.pb)) << batch << " " << l;
      ASSERT_TRUE(same_bits(c.overlap[l], one.overlap)) << batch << " " << l;
      ASSERT_TRUE(same_bits(at(c.point), one.point)) << batch << " " << l;
      ASSERT_TRUE(same_bits(c.slope[l], one.slope)) << batch << " " << l;
      zero_normals += one.normal == Vec3{};
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4000 * static_cast<int>(kLanes));
  EXPECT_GT(zero_normals, compared / 10);  // the equal-direction pairs took normalized()'s zero branch
}

}  // namespace
}  // namespace demix::growth
