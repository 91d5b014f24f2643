// The multilevel Verlet neighbour list (Ogarko & Luding 2012) against brute
// force, and the contact-history bookkeeping across rebuilds and compaction.
//
// Oracle: brute_force_pairs, all i < j with |x_i - x_j| < r_i + r_j + skin.
// Verlet guarantee (Verlet 1967; Allen & Tildesley 1987, sec. 5.3.1): if no
// particle has moved more than skin/2 since the last build, every pair now in
// contact (|x_i - x_j| < r_i + r_j) is in the list, because the gap of such a
// pair can have shrunk by at most skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "core/parallel.hpp"
#include "neighbor/neighbor_list.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

using PairSet = std::set<std::pair<int, int>>;

PairSet list_pairs(const NeighborList& nl) {
  PairSet out;
  const auto& rs = nl.row_start();
  const auto& col = nl.col();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) out.emplace(int(i), col[k]);
  return out;
}

// Structural invariants of the compressed rows: j > i, sorted, no duplicates,
// and every pair's first member is its row.
void expect_well_formed(const NeighborList& nl, std::size_t n) {
  const auto& rs = nl.row_start();
  ASSERT_EQ(rs.size(), n + 1);
  EXPECT_EQ(rs.front(), 0);
  EXPECT_EQ(static_cast<std::size_t>(rs.back()), nl.col().size());
  EXPECT_EQ(nl.history_size(), nl.col().size());
  ASSERT_EQ(nl.first().size(), nl.col().size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      EXPECT_EQ(nl.first()[k], static_cast<std::int32_t>(i));
      EXPECT_GT(nl.col()[k], static_cast<std::int32_t>(i));
      if (k > rs[i]) {
        EXPECT_GT(nl.col()[k], nl.col()[k - 1]);
      }
    }
}

PairSet brute(const Particles& p, double skin) {
  const auto v = brute_force_pairs(p, skin);
  return PairSet(v.begin(), v.end());
}

// n spheres at uniform random positions in a cube sized for the given volume
// fraction (overlaps allowed: the list is purely geometric).
Particles random_particles(int n, const std::vector<double>& radii_choice, double r_lo, double r_hi, double fraction,
                           std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> r(n);
  double vol = 0;
  for (int i = 0; i < n; ++i) {
    r[i] = radii_choice.empty() ? r_lo + (r_hi - r_lo) * u(rng)
                                : radii_choice[static_cast<std::size_t>(u(rng) * radii_choice.size())];
    vol += 4.0 / 3.0 * 3.14159265358979 * r[i] * r[i] * r[i];
  }
  const double side = std::cbrt(vol / fraction);
  Particles p;
  for (int i = 0; i < n; ++i) p.add(i + 1, 0, r[i], 1000, {side * u(rng), side * u(rng), side * u(rng)});
  return p;
}

struct Case {
  const char* name;
  int n;
  std::vector<double> choice;  // discrete radii, or empty for uniform [lo, hi]
  double lo, hi;
};

std::vector<Case> cases() {
  return {
      {"monodisperse", 3000, {1.0}, 0, 0},
      {"ratio 2 uniform", 3000, {}, 1.0, 2.0},
      {"ratio 10 uniform", 2000, {}, 1.0, 10.0},
      {"ratio 10 bidisperse", 2000, {1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0}, 0, 0},
      {"three sizes 1, 3.5, 10", 2000, {1.0, 1.0, 1.0, 1.0, 3.5, 3.5, 10.0}, 0, 0},
  };
}

TEST(NeighborList, MatchesBruteForceAfterBuildAndAfterMoves) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> gauss(0, 1);
  for (const Case& c : cases()) {
    for (double fraction : {0.05, 0.4}) {
      Particles p = random_particles(c.n, c.choice, c.lo, c.hi, fraction, rng);
      double rmin = 1e300;
      for (double r : p.radius) rmin = std::min(rmin, r);
      for (double skin : {0.0, 0.3 * rmin, 2.0 * rmin}) {
        NeighborList nl(skin);
        nl.build(p);
        expect_well_formed(nl, p.size());
        EXPECT_EQ(list_pairs(nl), brute(p, skin)) << c.name << ", fraction " << fraction << ", skin " << skin;
        if (c.hi >= 10 || (!c.choice.empty() && c.choice.back() >= 10)) {
          EXPECT_GE(nl.levels(), 2) << c.name << ": the multilevel path is not exercised";
        }
        // Move everything: small jitter for most, large jumps for a few.
        Particles q = p;
        for (std::size_t i = 0; i < q.size(); ++i) {
          const double scale = (i % 10 == 0) ? 5.0 * q.radius[i] : 0.2 * rmin;
          q.x[i] += Vec3{gauss(rng), gauss(rng), gauss(rng)} * scale;
        }
        EXPECT_TRUE(nl.needs_rebuild(q));
        nl.build(q);
        expect_well_formed(nl, q.size());
        EXPECT_EQ(list_pairs(nl), brute(q, skin)) << c.name << " after moves, fraction " << fraction;
      }
    }
  }
}

TEST(NeighborList, FarFlungParticleDoesNotBreakTheGrid) {
  std::mt19937_64 rng(7);
  Particles p = random_particles(500, {}, 1.0, 3.0, 0.3, rng);
  p.add(1000, 0, 1.0, 1000, {1e4, -3e3, 5e3});        // far away, alone
  p.add(1001, 0, 2.0, 1000, {1e4 + 2.5, -3e3, 5e3});  // and a neighbour of it
  NeighborList nl(0.5);
  nl.build(p);
  EXPECT_EQ(list_pairs(nl), brute(p, 0.5));
  EXPECT_TRUE(list_pairs(nl).count({500, 501}));
}

TEST(NeighborList, VerletSkinGuaranteeAndRebuildCriterion) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& c : cases()) {
    Particles p = random_particles(c.n, c.choice, c.lo, c.hi, 0.4, rng);
    const double skin = 0.4;
    NeighborList nl(skin);
    nl.build(p);
    // Every particle moves by less than skin / 2: no rebuild needed, and every
    // pair now in contact is already listed.
    Particles q = p;
    for (std::size_t i = 0; i < q.size(); ++i) {
      Vec3 d{u(rng), u(rng), u(rng)};
      d = normalized(d) * (0.499 * skin * std::fabs(u(rng)));
      q.x[i] += d;
    }
    EXPECT_FALSE(nl.needs_rebuild(q)) << c.name;
    const PairSet listed = list_pairs(nl);
    for (const auto& pr : brute(q, 0.0)) {
      EXPECT_TRUE(listed.count(pr)) << c.name << " missed " << pr.first << "," << pr.second;
    }
    // One particle moving just over skin / 2 triggers a rebuild.
    q.x[17] = p.x[17] + Vec3{0.501 * skin, 0, 0};
    EXPECT_TRUE(nl.needs_rebuild(q)) << c.name;
    // So does a change in the number of particles.
    Particles r = p;
    r.add(99999, 0, 1.0, 1000, {0, 0, 0});
    EXPECT_TRUE(nl.needs_rebuild(r)) << c.name;
  }
}

ContactHistory tag(int i, int j) { return {Vec3{double(i), double(j), 1.0}, Vec3{0.5, double(i + j), 0}}; }

// Every listed pair tagged by its particles' ids: a history naming them and a
// touching flag from them, which follow the pair through renumberings.
void tag_pairs_by_id(NeighborList& nl, const Particles& p) {
  for (std::size_t i = 0; i + 1 < nl.row_start().size(); ++i)
    for (std::int32_t k = nl.row_start()[i]; k < nl.row_start()[i + 1]; ++k) {
      const std::int64_t a = p.id[i], b = p.id[nl.col()[k]];
      nl.set_history(k, tag(static_cast<int>(a), static_cast<int>(b)));
      nl.touching()[k] = static_cast<std::uint8_t>((a + b) % 2);
    }
}

// Every listed pair's history set to tag(i, j) of its slots.
void tag_by_slot(NeighborList& nl) {
  const auto& rs = nl.row_start();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) nl.set_history(k, tag(int(i), nl.col()[k]));
}

// After a rebuild: each pair listed before (by slots) kept its tag and is
// touching, each new one starts fresh. Returns the kept pairs and the new
// pairs with a member at or beyond fresh_from.
std::pair<std::size_t, std::size_t> expect_carried_by_slot(const NeighborList& nl, const PairSet& before,
                                                           int fresh_from = 0) {
  std::size_t kept = 0, fresh = 0;
  const auto& rs = nl.row_start();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      const int j = nl.col()[k];
      const ContactHistory h = nl.history(k);
      if (before.count({int(i), j})) {
        const ContactHistory t = tag(int(i), j);
        EXPECT_TRUE(h.tangential == t.tangential && h.rolling == t.rolling) << i << "," << j;
        EXPECT_EQ(nl.touching()[k], 1) << i << "," << j;
        ++kept;
      } else {
        EXPECT_TRUE(h.tangential == Vec3{} && h.rolling == Vec3{}) << "new pair " << i << "," << j;
        EXPECT_EQ(nl.touching()[k], 0) << i << "," << j;
        fresh += j >= fresh_from;
      }
    }
  return {kept, fresh};
}

// Pair k of row i still carries the tag of tag_pairs_by_id.
void expect_id_tag(const NeighborList& nl, const Particles& p, std::size_t i, std::int32_t k) {
  const std::int64_t a = p.id[i], b = p.id[nl.col()[k]];
  const ContactHistory t = tag(static_cast<int>(a), static_cast<int>(b)), h = nl.history(k);
  EXPECT_TRUE(h.tangential == t.tangential && h.rolling == t.rolling) << a << "," << b;
  EXPECT_EQ(nl.touching()[k], static_cast<std::uint8_t>((a + b) % 2)) << a << "," << b;
}

TEST(NeighborList, HistoryOfSurvivingPairsIsCarriedAcrossRebuilds) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0, 1);
  Particles p = random_particles(1500, {1.0, 1.0, 3.5, 10.0}, 0, 0, 0.35, rng);
  const double skin = 0.5;
  NeighborList nl(skin);
  nl.build(p);
  // Tag every listed pair with a history naming it.
  tag_by_slot(nl);
  const PairSet before = list_pairs(nl);
  // Move particles (some pairs leave the list, others join) and rebuild.
  for (std::size_t i = 0; i < p.size(); ++i) p.x[i] += Vec3{gauss(rng), gauss(rng), gauss(rng)} * 0.6;
  nl.build(p);
  EXPECT_EQ(list_pairs(nl), brute(p, skin));
  const auto [kept, fresh] = expect_carried_by_slot(nl, before);
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(fresh, 20u);

  // A pair that leaves the list forgets its history even if it comes back.
  std::size_t i0 = 0;
  while (nl.row_start()[i0] == nl.row_start()[i0 + 1]) ++i0;  // first non-empty row
  const int a = nl.col()[nl.row_start()[i0]];                 // pair (i0, a), tagged above
  const Vec3 xa = p.x[a];
  p.x[a] = Vec3{1e4, 1e4, 1e4};
  nl.build(p);
  EXPECT_FALSE(list_pairs(nl).count({int(i0), a}));
  p.x[a] = xa;
  nl.build(p);
  ASSERT_TRUE(list_pairs(nl).count({int(i0), a}));
  for (std::int32_t k = nl.row_start()[i0]; k < nl.row_start()[i0 + 1]; ++k)
    if (nl.col()[k] == a) {
      EXPECT_TRUE(nl.history(k).tangential == Vec3{} && nl.history(k).rolling == Vec3{});
    }
}

// Particles added to the store after a build and not appended: the next
// build finds their pairs fresh, and the old pairs' histories come from the
// last build's rows, which cover only the particles there were then.
TEST(NeighborList, RebuildAfterParticlesWereAddedKeepsTheOldPairsHistories) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p = random_particles(1500, {1.0, 1.0, 2.5}, 0, 0, 0.35, rng);
  const double skin = 0.5;
  NeighborList nl(skin);
  nl.build(p);
  tag_by_slot(nl);
  const PairSet before = list_pairs(nl);
  double side = 0;
  for (const Vec3& x : p.x) side = std::max({side, x.x, x.y, x.z});
  for (int k = 0; k < 300; ++k) p.add(5000 + k, 0, 1.0, 1000, {side * u(rng), side * u(rng), side * u(rng)});
  nl.build(p);
  expect_well_formed(nl, p.size());
  EXPECT_EQ(list_pairs(nl), brute(p, skin));
  const auto [kept, fresh] = expect_carried_by_slot(nl, before, 1500);
  EXPECT_EQ(kept, before.size());
  EXPECT_GT(fresh, 300u);
}

// On several threads a build sorts its pairs into rows by groups of the
// search's lists, each thread counting its own (sort_by_row, taken from
// kThreadedScanFrom pairs up): the rows are those of one thread's build and of brute
// force, histories carried alike, for one size level and for several.
TEST(NeighborList, ThreadedBuildGivesTheSameRows) {
  std::mt19937_64 rng(41);
  for (const std::vector<double> radii : {std::vector<double>{1.0}, std::vector<double>{1.0, 1.0, 4.0}}) {
    Particles p = random_particles(10000, radii, 0, 0, 0.45, rng);
    const double skin = 2.0;
    NeighborList one(skin), two(skin);
    one.build(p, 1);
    two.build(p, 2);
    ASSERT_GE(one.pair_count(), kThreadedScanFrom) << "the threaded sort is not exercised";
    expect_well_formed(two, p.size());
    EXPECT_EQ(two.row_start(), one.row_start());
    EXPECT_EQ(two.col(), one.col());
    EXPECT_EQ(list_pairs(two), brute(p, skin));
    // A second build carries the histories over the same way.
    tag_pairs_by_id(one, p);
    tag_pairs_by_id(two, p);
    one.build(p, 1);
    two.build(p, 2);
    ASSERT_EQ(two.col(), one.col());
    for (std::size_t k = 0; k < one.pair_count(); ++k) {
      ASSERT_EQ(two.history(k).tangential, one.history(k).tangential) << k;
      ASSERT_EQ(two.touching()[k], one.touching()[k]) << k;
    }
  }
}

// Particles appended to the store (an insertion) join the list without a
// rebuild (NeighborList::append): with the old particles where they were at
// the build, the list must be the brute-force list of all of them, in
// well-formed rows, every old pair keeping its history and its touching flag,
// and the new pairs starting fresh. The new particles are put among the old
// ones, so that rows all through the list gain pairs and move, and near each
// other.
TEST(NeighborList, AppendedParticlesJoinTheListAsABuildWouldHaveThem) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p = random_particles(1200, {1.0, 1.0, 3.5}, 0, 0, 0.3, rng);
  const double skin = 0.5;
  NeighborList nl(skin);
  nl.build(p);
  tag_pairs_by_id(nl, p);
  const PairSet before = list_pairs(nl);
  Vec3 lo = p.x[0], hi = p.x[0];
  for (const Vec3& x : p.x)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[d]), hi[d] = std::max(hi[d], x[d]);
  // Batches 0 and 1 among the old ones, 2 a row of touching newcomers, 3
  // astride the build's box, partly outside it (the search through the
  // build's grids, whose edge cells take what lies beyond).
  for (int batch = 0; batch < 4; ++batch) {
    const std::size_t first_new = p.size();
    for (int k = 0; k < 25; ++k) {
      const Vec3 at =
          batch < 2    ? Vec3{lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng)}
          : batch == 2 ? p.x[first_new - 1] + Vec3{0.3 * k, 0, 0}
                       : Vec3{hi.x - 2 + 5 * u(rng), lo.y + (hi.y - lo.y) * u(rng), hi.z - 2 + 5 * u(rng)};
      p.add(static_cast<std::int64_t>(p.size()) + 1, 0, k % 3 == 0 ? 3.5 : 1.0, 1000, at);
    }
    ASSERT_FALSE(nl.covers(p));
    ASSERT_TRUE(nl.append(p, first_new, batch == 3 ? 2 : 1)) << "batch " << batch;
    ASSERT_TRUE(nl.covers(p));
    expect_well_formed(nl, p.size());
    EXPECT_EQ(list_pairs(nl), brute(p, skin)) << "batch " << batch;
  }
  std::size_t kept = 0, fresh = 0;
  for (std::size_t i = 0; i + 1 < nl.row_start().size(); ++i)
    for (std::int32_t k = nl.row_start()[i]; k < nl.row_start()[i + 1]; ++k) {
      const int j = nl.col()[k];
      const ContactHistory h = nl.history(k);
      if (before.count({int(i), j})) {
        expect_id_tag(nl, p, i, k);
        ++kept;
      } else {
        EXPECT_TRUE(h.tangential == Vec3{} && h.rolling == Vec3{}) << "new pair " << i << "," << j;
        EXPECT_EQ(nl.touching()[k], 0) << "new pair " << i << "," << j;
        ++fresh;
      }
    }
  EXPECT_EQ(kept, before.size());
  EXPECT_GT(fresh, 60u);
  EXPECT_EQ(nl.appends(), 4u);
  // append refuses a list that does not cover the store up to first_new, and
  // an invalid one.
  const std::size_t n = p.size();
  p.add(static_cast<std::int64_t>(n) + 1, 0, 1.0, 1000, lo);
  p.add(static_cast<std::int64_t>(n) + 2, 0, 1.0, 1000, hi);
  EXPECT_FALSE(nl.append(p, n + 1)) << "particle n is not covered";
  nl.invalidate();
  EXPECT_FALSE(nl.append(p, n));
}

// Particles removed from the store (leaving the domain) leave the list
// without a rebuild (NeighborList::compact): with nothing moved, the list is
// the brute-force list of the particles kept, well formed, and each kept pair
// keeps its history and touching flag under its new numbers.
TEST(NeighborList, CompactionInPlaceKeepsTheListOfTheParticlesLeft) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p = random_particles(1500, {1.0, 1.0, 3.5}, 0, 0, 0.3, rng);
  const double skin = 0.5;
  NeighborList nl(skin);
  nl.build(p);
  tag_pairs_by_id(nl, p);
  const std::size_t pairs_before = nl.pair_count();
  std::vector<char> keep(p.size(), 1);
  for (std::size_t i = 0; i < p.size(); ++i) keep[i] = u(rng) > 0.1;
  keep[0] = 0;
  keep[p.size() - 1] = 0;  // the first and the last go too
  const auto map = p.compact(keep);
  ASSERT_TRUE(nl.compact(map, p));
  ASSERT_TRUE(nl.covers(p));
  expect_well_formed(nl, p.size());
  EXPECT_EQ(list_pairs(nl), brute(p, skin));
  EXPECT_LT(nl.pair_count(), pairs_before);
  for (std::size_t i = 0; i + 1 < nl.row_start().size(); ++i)
    for (std::int32_t k = nl.row_start()[i]; k < nl.row_start()[i + 1]; ++k) expect_id_tag(nl, p, i, k);
  // Particles appended after the compaction join the compacted list as a
  // build would have them (the build's grids hold the old numbers: append
  // tests every particle then).
  // Two batches of as many as were removed: the second one's first number
  // is the first the build's grids did not know, so stale grids would be
  // used there.
  const std::size_t removed = 1500 - p.size();
  for (int batch = 0; batch < 2; ++batch) {
    const std::size_t first_new = p.size();
    for (std::size_t k = 0; k < removed; ++k)
      p.add(static_cast<std::int64_t>(5000 + p.size()), 0, k % 3 == 0 ? 3.5 : 1.0, 1000,
            p.x[(7 * k) % first_new] + Vec3{0.4, 0.2, 0});
    ASSERT_TRUE(nl.append(p, first_new)) << "batch " << batch;
    expect_well_formed(nl, p.size());
    EXPECT_EQ(list_pairs(nl), brute(p, skin)) << "batch " << batch;
  }
  // Not for a list that did not cover the store.
  nl.invalidate();
  std::vector<char> all(p.size(), 1);
  all[3] = 0;
  EXPECT_FALSE(nl.compact(p.compact(all), p));
}

TEST(NeighborList, RemapAfterCompactionKeepsHistoriesOfSurvivingPairs) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p = random_particles(1200, {}, 1.0, 4.0, 0.35, rng);
  const double skin = 0.3;
  NeighborList nl(skin);
  nl.build(p);
  // Tag each pair by the particles' stable ids.
  auto id_tag = [&](const Particles& q, int i, int j) { return tag(int(q.id[i]), int(q.id[j])); };
  {
    const auto& rs = nl.row_start();
    for (std::size_t i = 0; i + 1 < rs.size(); ++i)
      for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) nl.set_history(k, id_tag(p, int(i), nl.col()[k]));
  }
  std::set<std::pair<std::int64_t, std::int64_t>> before_ids;
  for (const auto& pr : list_pairs(nl)) before_ids.emplace(p.id[pr.first], p.id[pr.second]);
  // Remove a third of the particles.
  std::vector<char> keep(p.size());
  for (auto& k : keep) k = u(rng) > 1.0 / 3.0;
  const auto map = p.compact(keep);
  nl.remap(map);
  EXPECT_FALSE(nl.valid());
  EXPECT_TRUE(nl.needs_rebuild(p));
  nl.build(p);
  expect_well_formed(nl, p.size());
  EXPECT_EQ(list_pairs(nl), brute(p, skin));
  std::size_t kept = 0;
  const auto& rs = nl.row_start();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      const int j = nl.col()[k];
      const ContactHistory h = nl.history(k);
      // Nothing moved, so every surviving pair was listed before.
      ASSERT_TRUE(before_ids.count({p.id[i], p.id[j]}));
      const ContactHistory t = id_tag(p, int(i), j);
      EXPECT_TRUE(h.tangential == t.tangential && h.rolling == t.rolling) << "ids " << p.id[i] << "," << p.id[j];
      ++kept;
    }
  EXPECT_GT(kept, 500u);
}

// Two renumberings before one build (particles leave, then the store is
// reordered along space in the same step): the histories follow both, and a
// pair whose members swap order carries its history negated.
TEST(NeighborList, TwoRemapsBeforeABuildKeepTheHistoriesOfBoth) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p = random_particles(1200, {}, 1.0, 3.0, 0.35, rng);
  const double skin = 0.3;
  NeighborList nl(skin);
  nl.build(p);
  // Tagged by the ids, which ascend with the slots here.
  const auto& rs0 = nl.row_start();
  for (std::size_t i = 0; i + 1 < rs0.size(); ++i)
    for (std::int32_t k = rs0[i]; k < rs0[i + 1]; ++k) nl.set_history(k, tag(int(p.id[i]), int(p.id[nl.col()[k]])));
  std::vector<char> keep(p.size());
  for (auto& k : keep) k = u(rng) > 0.25;
  nl.remap(p.compact(keep));
  std::vector<std::int64_t> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::int64_t>(order.size() - 1 - k);
  std::swap(order[10], order[500]);
  nl.remap(p.permute(order));
  nl.build(p);
  EXPECT_EQ(list_pairs(nl), brute(p, skin));
  std::size_t flipped = 0;
  const auto& rs = nl.row_start();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i)
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      const std::int64_t a = p.id[i], b = p.id[nl.col()[k]];
      const ContactHistory t = a < b ? tag(int(a), int(b)) : tag(int(b), int(a));
      const double sign = a < b ? 1.0 : -1.0;
      flipped += a > b;
      const ContactHistory h = nl.history(k);
      EXPECT_TRUE(h.tangential == t.tangential * sign && h.rolling == t.rolling * sign) << "ids " << a << "," << b;
    }
  EXPECT_GT(flipped, 500u);
}

// The same bookkeeping inside a running simulation: a sphere leaving the
// domain mid-way through an oblique frictional collision of two others (and
// while a fourth sits on a tilted floor with a loaded friction spring)
// compacts the slots; the survivors must evolve exactly as in a run without
// the leaving sphere, which only holds if both the pair history and the wall
// history follow their particles.
TEST(NeighborList, SimulationKeepsHistoriesWhenAParticleLeaves) {
  const Species glass{"glass", 2500, 1e8, 0.25};
  PairInput pi;
  pi.restitution = 0.6;
  pi.friction = 0.8;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.2;
  const double r = 0.005, dt = 2e-7;
  auto build = [&](bool with_leaver) {
    Simulation sim = testing::make_sim(glass, glass, pi, dt, {0.5, 0, -9.81});
    sim.set_domain(Box{{-1, -1, -1}, {1, 1, 1}});
    sim.set_skin(0.2 * r);
    Wall floor;
    floor.species = 1;
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(floor);
    // Leaves through x = 1 at t = 2e-4 s, about mid-way through the collision
    // below (Hertz duration ~4.5e-4 s at 0.6 m/s).
    if (with_leaver) sim.add_particle(0, r, {1.0 - 4e-4, 0.5, 0.5}, {2.0, 0, 0});
    // An oblique collision, impact parameter 0.2 of the diameter, 1 um apart.
    const double dx = std::sqrt((2 * r + 1e-6) * (2 * r + 1e-6) - (0.4 * r) * (0.4 * r));
    sim.add_particle(0, r, {-0.3, 0, 0.5}, {0.3, 0, 0});
    sim.add_particle(0, r, {-0.3 + dx, 0.4 * r, 0.5}, {-0.3, 0, 0});
    sim.add_particle(0, r, {0.3, 0, r - 2e-6});  // on the floor
    sim.compute_forces();
    return sim;
  };
  Simulation a = build(true), b = build(false);
  bool left = false;
  std::size_t pair_steps_after = 0;
  for (int n = 0; n < 5000; ++n) {
    a.step();
    b.step();
    if (a.particles().size() == 3 && !left) {
      left = true;
      EXPECT_GT(a.stats().particle_contacts, 0u) << "the leaver must go while the pair is in contact";
    }
    if (left && b.stats().particle_contacts > 0) ++pair_steps_after;
  }
  ASSERT_TRUE(left);
  EXPECT_EQ(a.lost_particles(), 1u);
  EXPECT_GT(pair_steps_after, 10u);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < b.particles().size(); ++i) {
    const double vs = norm(b.particles().v[i]) + 1e-3, ws = norm(b.particles().omega[i]) * r + 1e-3;
    EXPECT_LT(norm(a.particles().x[i] - b.particles().x[i]), 1e-12) << i;
    EXPECT_LT(norm(a.particles().v[i] - b.particles().v[i]), 1e-12 * vs) << i;
    EXPECT_LT(norm(a.particles().omega[i] - b.particles().omega[i]) * r, 1e-12 * ws) << i;
  }
}

}  // namespace
}  // namespace demix

namespace demix {
namespace {

// A block the list says cannot reach a box holds no sphere that reaches it,
// with every sphere moved by just under half the skin along an axis since
// the build (the most a valid list allows), for boxes all over the bed, on
// one thread and on two, and also after the skin shrank (a pour's new
// smallest sphere): the margin is the skin the particles moved under. After
// a compaction no rows are in blocks until the next build.
TEST(NeighborList, BlocksThatCannotReachABoxHoldNoSphereThatDoes) {
  std::mt19937_64 rng(77);
  for (int threads : {1, 2})
    for (bool shrink : {false, true}) {
      Particles p = random_particles(3000, {1.0}, 0, 0, 0.3, rng);  // equal radii: no slack from a larger one
      // In Morton order of cells (as a renumbering leaves them, compact on
      // every axis): a block's box is small in x, y and z alike.
      auto morton = [&](const Vec3& x) {
        std::uint64_t key = 0;
        for (int bit = 0; bit < 10; ++bit)
          for (int d = 0; d < 3; ++d) {
            const auto c = static_cast<std::uint64_t>(std::clamp(x[d] + 512.0, 0.0, 1023.0));
            key |= ((c >> bit) & 1u) << (3 * bit + d);
          }
        return key;
      };
      std::vector<std::int64_t> order(p.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(),
                [&](std::int64_t i, std::int64_t j) { return morton(p.x[i]) < morton(p.x[j]); });
      p.permute(order);
      const double skin = 0.4;
      NeighborList nl(skin);
      nl.build(p, threads);
      ASSERT_EQ(nl.boxed_rows(), p.size());
      const std::vector<Vec3> at_build = p.x;
      std::uniform_int_distribution<int> axis(0, 5);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const int k = axis(rng);
        p.x[i][k % 3] += (k < 3 ? 1 : -1) * 0.5 * skin * 0.999;
        ASSERT_FALSE(nl.moved_too_far(i, p.x[i]));
      }
      if (shrink) nl.set_skin(0.25 * skin);
      Vec3 lo{1e9, 1e9, 1e9}, hi = -lo;
      for (const Vec3& x : p.x)
        for (int d = 0; d < 3; ++d) {
          lo[d] = std::min(lo[d], x[d]);
          hi[d] = std::max(hi[d], x[d]);
        }
      // Boxes all over the bed, and boxes just beyond each block's box at the
      // build on each side (a tenth of the skin past where its spheres could
      // reach unmoved): only the spheres that moved out reach those.
      struct Query {
        Vec3 a, b;
        double pad;
      };
      std::vector<Query> queries;
      std::uniform_real_distribution<double> where(0, 1), size(0, 0.2);
      for (int trial = 0; trial < 300; ++trial) {
        Query q;
        for (int d = 0; d < 3; ++d) {
          q.a[d] = lo[d] + where(rng) * (hi[d] - lo[d]);
          q.b[d] = q.a[d] + size(rng) * (hi[d] - lo[d]);
        }
        q.pad = 0.5 * where(rng);
        queries.push_back(q);
      }
      for (std::size_t first = 0; first < p.size(); first += NeighborList::kBoxBlock) {
        Vec3 blo{1e9, 1e9, 1e9}, bhi = -blo;
        for (std::size_t i = first; i < std::min(p.size(), first + NeighborList::kBoxBlock); ++i)
          for (int d = 0; d < 3; ++d) {
            blo[d] = std::min(blo[d], at_build[i][d]);
            bhi[d] = std::max(bhi[d], at_build[i][d]);
          }
        const double pad = 0.1, reach = pad + 1.0 + 0.1 * skin;  // radius 1
        for (int d = 0; d < 3; ++d) {
          Query up{blo, bhi, pad}, down{blo, bhi, pad};
          up.a[d] = bhi[d] + reach;
          up.b[d] = up.a[d] + 0.1;
          down.b[d] = blo[d] - reach;
          down.a[d] = down.b[d] - 0.1;
          queries.push_back(up);
          queries.push_back(down);
        }
      }
      std::size_t skipped = 0;
      for (const Query& q : queries) {
        const Vec3 &a = q.a, &b = q.b;
        const double pad = q.pad;
        for (std::size_t i = 0; i < p.size(); ++i) {
          const double m = pad + p.radius[i];
          const bool reaches = p.x[i].x > a.x - m && p.x[i].x < b.x + m && p.x[i].y > a.y - m &&
                               p.x[i].y < b.y + m && p.x[i].z > a.z - m && p.x[i].z < b.z + m;
          const bool may = nl.block_may_reach(i / NeighborList::kBoxBlock, a, b, pad);
          if (reaches) ASSERT_TRUE(may) << "sphere " << i << " reaches the box; its block was skipped";
          skipped += !may;
        }
      }
      EXPECT_GT(skipped, p.size() * 150) << "the blocks skip little: the test would hardly fail";
      std::vector<std::int64_t> map(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) map[i] = i == 5 ? -1 : static_cast<std::int64_t>(i < 5 ? i : i - 1);
      std::vector<char> keep(p.size(), 1);
      keep[5] = 0;
      p.compact(keep);
      ASSERT_TRUE(nl.compact(map, p));
      EXPECT_EQ(nl.boxed_rows(), 0u);
    }
}

}  // namespace
}  // namespace demix
