#pragma once
// The contact law on a batch of particle-wall contacts at once: the wall
// counterpart of PairBatch (pair_batch.hpp).
//
// The wall loop (wall_forces.cpp) tests a chunk of candidates against one
// primitive and stages each touching one here with what needs the wall's pose,
// computed in scalar (world normal, contact point, wall velocity there). The
// rest of the geometry (wall_body_geometry) and the contact law then run on
// SIMD lanes, and the results come back in staging order. A contact's numbers
// are those of the one-contact path, wall_geometry and evaluate_contact, to the
// last bit: the same source on each lane, and a partly filled group is padded
// with copies of its last contact whose results are dropped.
#include <algorithm>
#include <cstdint>
#include <optional>

#include "sim/lane_results.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/wall_contact.hpp"

namespace demix {

class WallBatch {
 public:
  static constexpr std::size_t kCapacity = 64;

  // `history` is the primitive's, indexed by particle; null for contacts
  // staged each with its own history (a mesh wall's slots, stage_own).
  WallBatch(const Particles& p, const MaterialTable& materials, int wall_species, Vec3 wall_omega,
            ContactHistory* history, double history_dt)
      : p_(p),
        materials_(materials),
        wall_species_(wall_species),
        wall_omega_(wall_omega),
        hist_(history),
        dt_(history_dt) {
    // One law for every particle species against this wall: broadcast once
    // (as in PairBatch).
    bool one = true;
    for (int s = 1; s < materials.count(); ++s)
      one = one && materials.law_id(s, wall_species) == materials.law_id(0, wall_species);
    if (one) one_law_ = lane_law(materials.pair(0, wall_species));
  }

  bool full() const { return count_ == kCapacity; }
  std::size_t size() const { return count_; }
  void clear() { count_ = 0; }

  void stage(std::int32_t i, Vec3 normal, Vec3 cp, Vec3 wall_velocity, double overlap) {
    stage_if(true, i, normal, cp, wall_velocity, overlap);
  }
  // Writes the candidate into the next slot and keeps it only if it touches:
  // a loop that stages this way has no branch on touching.
  void stage_if(bool touches, std::int32_t i, Vec3 normal, Vec3 cp, Vec3 wall_velocity, double overlap) {
    const std::size_t c = count_;
    i_[c] = i;
    cp_[c] = cp;
    nx_[c] = normal.x, ny_[c] = normal.y, nz_[c] = normal.z;
    vx_[c] = wall_velocity.x, vy_[c] = wall_velocity.y, vz_[c] = wall_velocity.z;
    overlap_[c] = overlap;
    count_ += touches;
  }

  // A contact with its own history (the batch made without one).
  void stage_own(std::int32_t i, ContactHistory* history, Vec3 normal, Vec3 cp, Vec3 wall_velocity, double overlap) {
    own_[count_] = history;
    stage_if(true, i, normal, cp, wall_velocity, overlap);
  }

  // Evaluates every staged contact, writes its new history, and leaves its
  // force and torques below.
  void evaluate() {
    if (count_ == 0) return;
    const std::size_t groups = (count_ + kLanes - 1) / kLanes;
    for (std::size_t c = count_; c < groups * kLanes; ++c) {  // pad the last group
      const std::size_t last = count_ - 1;
      i_[c] = i_[last];
      nx_[c] = nx_[last], ny_[c] = ny_[last], nz_[c] = nz_[last];
      vx_[c] = vx_[last], vy_[c] = vy_[last], vz_[c] = vz_[last];
      overlap_[c] = overlap_[last];
      own_[c] = own_[last];
    }
    for (std::size_t g = 0; g < groups; ++g) evaluate_group(g * kLanes);
  }

  // Evaluates the staged contacts, adds each one's force and torque to its
  // particle (p: the store the batch was made for) in staging order, and hands
  // the wall's share to to_wall(c, i, force on the particle, torque on the wall
  // about ref). Returns how many contacts there were, and empties the batch.
  template <class ToWall>
  std::size_t add_to(Particles& p, const Vec3& ref, ToWall&& to_wall) {
    evaluate();
    for (std::size_t c = 0; c < count_; ++c) {
      const auto i = static_cast<std::size_t>(i_[c]);
      const Vec3 f = force(c);
      p.force[i] += f;
      p.torque[i] += torque_i(c);
      to_wall(c, i, f, cross(cp_[c] - ref, -f) + torque_j(c));
    }
    const std::size_t n = count_;
    clear();
    return n;
  }

  std::int32_t i(std::size_t c) const { return i_[c]; }
  Vec3 force(std::size_t c) const { return out_.force(c); }
  Vec3 torque_i(std::size_t c) const { return out_.torque_i(c); }
  Vec3 torque_j(std::size_t c) const { return out_.torque_j(c); }
  // |F_n| of contact c (a mesh triangle's load).
  double normal_force(std::size_t c) const { return normal_force_[c]; }
  // The largest overlap / radius over every contact evaluated so far.
  double max_overlap_ratio() const { return out_.max_overlap_ratio(); }

 private:
  Lanes load(const double* a, std::size_t c) const { return Lanes(a + c, stdx::element_aligned); }
  Lanes gather(std::size_t c, const std::vector<double>& a) const {
    return Lanes([&](auto l) { return a[i_[c + l]]; });
  }
  Vec3T<Lanes> gather(std::size_t c, const std::vector<Vec3>& a) const {
    return gather_lanes([&](std::size_t l) { return &a[i_[c + l]]; });
  }

  void evaluate_group(std::size_t c) {
    const LawParams<Lanes>& law = one_law_ ? *one_law_ : laws_.of(materials_, [&](std::size_t l) {
      return materials_.law_id(p_.species[i_[c + l]], wall_species_);
    });
    WallBodies<Lanes> b;
    b.normal = {load(nx_, c), load(ny_, c), load(nz_, c)};
    b.wall_velocity = {load(vx_, c), load(vy_, c), load(vz_, c)};
    b.wall_omega = {Lanes(wall_omega_.x), Lanes(wall_omega_.y), Lanes(wall_omega_.z)};
    b.overlap = load(overlap_, c);
    b.radius = gather(c, p_.radius);
    b.mass = gather(c, p_.mass);
    b.inertia = gather(c, p_.inertia);
    b.v = gather(c, p_.v);
    b.omega = gather(c, p_.omega);
    const ContactGeometryT<Lanes> g = wall_body_geometry(b);

    ContactHistoryT<Lanes> h;
    h.tangential = gather_lanes([&](std::size_t l) { return &history(c + l).tangential; });
    const bool rolling = any_lane(law.rolling_epsd);  // only model C keeps a rolling history
    if (rolling) h.rolling = gather_lanes([&](std::size_t l) { return &history(c + l).rolling; });
    const ContactResultT<Lanes> r = evaluate_contact(law, g, h, dt_);

    const std::size_t valid = std::min(kLanes, count_ - c);  // padded lanes write nothing
    scatter_lanes(
        h.tangential, [&](std::size_t l) { return &history(c + l).tangential; }, valid);
    if (rolling)
      scatter_lanes(
          h.rolling, [&](std::size_t l) { return &history(c + l).rolling; }, valid);
    out_.store(c, r, g.overlap, b.radius);
    if (!hist_) lane_abs(r.normal_force).copy_to(normal_force_ + c, stdx::element_aligned);
  }
  ContactHistory& history(std::size_t c) const { return hist_ ? hist_[i_[c]] : *own_[c]; }

  const Particles& p_;
  const MaterialTable& materials_;
  int wall_species_;
  Vec3 wall_omega_;
  ContactHistory* hist_;
  double dt_;
  GroupLaws laws_;                           // each group's, when not one_law_
  std::optional<LawParams<Lanes>> one_law_;  // set when every contact has the same law
  std::size_t count_ = 0;
  // Room for a padded last group.
  static constexpr std::size_t kRoom = kCapacity + kLanes;
  std::int32_t i_[kRoom];
  Vec3 cp_[kRoom];
  double nx_[kRoom], ny_[kRoom], nz_[kRoom], vx_[kRoom], vy_[kRoom], vz_[kRoom], overlap_[kRoom];
  ContactHistory* own_[kRoom];  // each contact's history, without a primitive's
  double normal_force_[kRoom];  // |F_n|, for contacts with their own history
  LaneResults<kRoom> out_;
};

}  // namespace demix
