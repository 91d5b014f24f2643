#pragma once
// The contact law on a batch of particle-particle contacts at once.
//
// The pair loop (pair_forces.cpp) first finds the pairs that touch, in its
// canonical sweep order, and stages them here; each group of kLanes contacts
// then goes through pair_geometry and evaluate_contact instantiated on SIMD
// lanes, and the results come back in the same order to be added to the
// particles. One contact alone is dominated by the latency of its chain of
// square roots and divisions; several contacts side by side hide it.
//
// A contact's numbers do not depend on its lane or on its batch: the lane code
// is the scalar code on each lane (core/lanes.hpp), and a partly filled group
// is padded with copies of its last contact whose results are dropped.
#include <algorithm>
#include <cstdint>
#include <optional>

#include "sim/lane_results.hpp"
#include "sim/pair_kernel.hpp"

namespace demix {

class PairBatch {
 public:
  static constexpr std::size_t kCapacity = 16 * kLanes;

  // The history arrays are the neighbour list's, indexed by pair.
  PairBatch(const Particles& p, const MaterialTable& materials, Vec3* tangential, Vec3* rolling, double history_dt)
      : p_(p), materials_(materials), tangential_(tangential), rolling_(rolling), dt_(history_dt) {
    // One species: every contact has the same law, broadcast once here rather
    // than looked up for each group (that lookup was 2.5 % of a dense-bed run).
    if (materials.count() == 1) one_law_ = lane_law(materials.pair(0, 0));
  }

  // The staging slots, filled by the caller (i, j and the pair's index k into
  // the history) for contacts 0 .. n-1, then declared with set_size(n). Filling
  // through raw arrays lets the caller's loop keep its count in a register and
  // stage without a branch.
  std::int32_t* slots_i() { return i_; }
  std::int32_t* slots_j() { return j_; }
  std::int32_t* slots_k() { return k_; }
  void set_size(std::size_t n) { count_ = n; }
  std::size_t size() const { return count_; }

  // Evaluates every staged contact, writes its new history, and leaves its
  // force and torques in the arrays below.
  void evaluate() {
    if (count_ == 0) return;
    const std::size_t groups = (count_ + kLanes - 1) / kLanes;
    for (std::size_t c = count_; c < groups * kLanes; ++c) {  // pad the last group
      i_[c] = i_[count_ - 1];
      j_[c] = j_[count_ - 1];
      k_[c] = k_[count_ - 1];
    }
    for (std::size_t g = 0; g < groups; ++g) evaluate_group(g * kLanes);
  }

  std::int32_t i(std::size_t c) const { return i_[c]; }
  std::int32_t j(std::size_t c) const { return j_[c]; }
  Vec3 force(std::size_t c) const { return out_.force(c); }
  Vec3 torque_i(std::size_t c) const { return out_.torque_i(c); }
  Vec3 torque_j(std::size_t c) const { return out_.torque_j(c); }
  // The largest overlap / smaller radius over every contact evaluated so far.
  double max_overlap_ratio() const { return out_.max_overlap_ratio(); }

 private:
  template <class Get>
  Lanes gather(std::size_t c, Get get) const {
    return Lanes([&](auto l) { return get(c + l); });
  }
  Vec3T<Lanes> gather(std::size_t c, const std::vector<Vec3>& a, const std::int32_t* index) const {
    return gather_lanes([&](std::size_t l) { return &a[index[c + l]]; });
  }
  Lanes gather(std::size_t c, const std::vector<double>& a, const std::int32_t* index) const {
    return gather(c, [&](std::size_t q) { return a[index[q]]; });
  }

  LawParams<Lanes> law_lanes(std::size_t c) const {
    const PairParams* pp[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) pp[l] = &materials_.pair(p_.species[i_[c + l]], p_.species[j_[c + l]]);
    return lane_law(pp);
  }

  void evaluate_group(std::size_t c) {
    LawParams<Lanes> looked_up;
    const LawParams<Lanes>& law = one_law_ ? *one_law_ : (looked_up = law_lanes(c));
    PairBodies<Lanes> b;
    const Vec3T<Lanes> xi = gather(c, p_.x, i_), xj = gather(c, p_.x, j_);
    b.d = xi - xj;
    b.dist2 = norm2(b.d);
    b.ri = gather(c, p_.radius, i_);
    b.rj = gather(c, p_.radius, j_);
    b.mi = gather(c, p_.mass, i_);
    b.mj = gather(c, p_.mass, j_);
    if (any_lane(law.rolling_epsd)) {
      b.inertia_i = gather(c, p_.inertia, i_);
      b.inertia_j = gather(c, p_.inertia, j_);
    }
    b.vi = gather(c, p_.v, i_);
    b.vj = gather(c, p_.v, j_);
    b.wi = gather(c, p_.omega, i_);
    b.wj = gather(c, p_.omega, j_);
    Lanes smaller_radius;
    const ContactGeometryT<Lanes> g = pair_geometry(b, law.rolling_epsd, smaller_radius);

    ContactHistoryT<Lanes> h;
    auto hist = [&](const Vec3* part) { return gather_lanes([&](std::size_t l) { return &part[k_[c + l]]; }); };
    h.tangential = hist(tangential_);
    const bool rolling = any_lane(law.rolling_epsd);  // only model C keeps a rolling history
    if (rolling) h.rolling = hist(rolling_);
    const ContactResultT<Lanes> r = evaluate_contact(law, g, h, dt_);

    const std::size_t valid = std::min(kLanes, count_ - c);  // padded lanes write nothing
    scatter_lanes(h.tangential, [&](std::size_t l) { return &tangential_[k_[c + l]]; }, valid);
    if (rolling) scatter_lanes(h.rolling, [&](std::size_t l) { return &rolling_[k_[c + l]]; }, valid);
    out_.store(c, r, g.overlap, smaller_radius);
  }

  const Particles& p_;
  const MaterialTable& materials_;
  Vec3* tangential_;
  Vec3* rolling_;
  double dt_;
  std::optional<LawParams<Lanes>> one_law_;  // set when every contact has the same law
  std::size_t count_ = 0;
  // One slot more than the capacity: the caller writes a candidate before it
  // knows whether it counts.
  std::int32_t i_[kCapacity + 1], j_[kCapacity + 1], k_[kCapacity + 1];
  LaneResults<kCapacity> out_;
};

}  // namespace demix
