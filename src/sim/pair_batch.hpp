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
    // One law for every pair of species (one species, or several of one
    // material): broadcast once here rather than looked up for each group
    // (that lookup was 2.5 % of a dense-bed run).
    if (materials.law_count() == 1) one_law_ = lane_law(materials.law(0));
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

#if defined(__AVX512F__)
  // The first particles of a group's contacts, when they lie within eight
  // consecutive slots: the pairs are staged row by row, from the last row to
  // the first, so a group's first members are i_[c] >= ... >= i_[c + 7], and
  // in a dense packing they rarely spread over more than eight rows. Then each
  // quantity is one load of the eight slots base .. base + 7 and a permute to
  // the lanes, where a gather costs several times the instructions. Only data
  // movement: the same numbers as the gathers. (The intrinsics are the
  // zero-masked forms: the plain ones fill with an undefined vector, which
  // trips GCC 12's -Wuninitialized. Same instructions.)
  struct Window {
    std::size_t base;
    __m512i slot;         // lane l's slot - base, 0 .. 7
    __m512i px, py, pz;   // its x, y, z among the 24 doubles of eight vectors
    __mmask8 hx, hy, hz;  // lanes whose double lies in the third eight
  };
  bool first_members_window(std::size_t c, Window& w) const {
    const std::int32_t top = i_[c], bottom = i_[c + kLanes - 1];
    if (top < static_cast<std::int32_t>(kLanes) - 1 || top - bottom > static_cast<std::int32_t>(kLanes) - 1)
      return false;
    w.base = static_cast<std::size_t>(top) - (kLanes - 1);
    const __m256i rows = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(i_ + c));
    w.slot = _mm512_maskz_cvtepi32_epi64(0xff, _mm256_sub_epi32(rows, _mm256_set1_epi32(static_cast<int>(w.base))));
    w.px = _mm512_add_epi64(w.slot, _mm512_add_epi64(w.slot, w.slot));
    w.py = _mm512_add_epi64(w.px, _mm512_set1_epi64(1));
    w.pz = _mm512_add_epi64(w.px, _mm512_set1_epi64(2));
    const __m512i sixteen = _mm512_set1_epi64(16);
    w.hx = _mm512_cmpge_epi64_mask(w.px, sixteen);
    w.hy = _mm512_cmpge_epi64_mask(w.py, sixteen);
    w.hz = _mm512_cmpge_epi64_mask(w.pz, sixteen);
    return true;
  }
  static Lanes window_lanes(const std::vector<double>& a, const Window& w) {
    return Lanes(_mm512_maskz_permutexvar_pd(0xff, w.slot, _mm512_loadu_pd(a.data() + w.base)));
  }
  static Vec3T<Lanes> window_lanes(const std::vector<Vec3>& a, const Window& w) {
    const double* d = &a[w.base].x;
    const __m512d lo = _mm512_loadu_pd(d), mid = _mm512_loadu_pd(d + 8), hi = _mm512_loadu_pd(d + 16);
    // permutex2var picks from the first sixteen doubles; the lanes whose
    // double is in the third eight then take it from there.
    auto pick = [&](__m512i at, __mmask8 high) {
      return Lanes(_mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(lo, at, mid), high, at, hi));
    };
    return {pick(w.px, w.hx), pick(w.py, w.hy), pick(w.pz, w.hz)};
  }
#endif

  void evaluate_group(std::size_t c) {
    const LawParams<Lanes>& law = one_law_ ? *one_law_ : laws_.of(materials_, [&](std::size_t l) {
      return materials_.law_id(p_.species[i_[c + l]], p_.species[j_[c + l]]);
    });
    PairBodies<Lanes> b;
    Vec3T<Lanes> xi;
#if defined(__AVX512F__)
    Window w;
    if (first_members_window(c, w)) {
      xi = window_lanes(p_.x, w);
      b.ri = window_lanes(p_.radius, w);
      b.mi = window_lanes(p_.mass, w);
      b.vi = window_lanes(p_.v, w);
      b.wi = window_lanes(p_.omega, w);
    } else
#endif
    {
      xi = gather(c, p_.x, i_);
      b.ri = gather(c, p_.radius, i_);
      b.mi = gather(c, p_.mass, i_);
      b.vi = gather(c, p_.v, i_);
      b.wi = gather(c, p_.omega, i_);
    }
    const Vec3T<Lanes> xj = gather(c, p_.x, j_);
    b.d = xi - xj;
    b.dist2 = norm2(b.d);
    b.rj = gather(c, p_.radius, j_);
    b.mj = gather(c, p_.mass, j_);
    if (any_lane(law.rolling_epsd)) {
      b.inertia_i = gather(c, p_.inertia, i_);
      b.inertia_j = gather(c, p_.inertia, j_);
    }
    b.vj = gather(c, p_.v, j_);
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
    scatter_lanes(
        h.tangential, [&](std::size_t l) { return &tangential_[k_[c + l]]; }, valid);
    if (rolling)
      scatter_lanes(
          h.rolling, [&](std::size_t l) { return &rolling_[k_[c + l]]; }, valid);
    out_.store(c, r, g.overlap, smaller_radius);
  }

  const Particles& p_;
  const MaterialTable& materials_;
  Vec3* tangential_;
  Vec3* rolling_;
  double dt_;
  std::optional<LawParams<Lanes>> one_law_;  // set when every contact has the same law
  GroupLaws laws_;                           // else each group's
  std::size_t count_ = 0;
  // One slot more than the capacity: the caller writes a candidate before it
  // knows whether it counts.
  std::int32_t i_[kCapacity + 1], j_[kCapacity + 1], k_[kCapacity + 1];
  LaneResults<kCapacity> out_;
};

}  // namespace demix
