// ShapePairForces::law_on_lanes (shape_pair_forces.hpp): the touching pairs
// of a touching_on_lanes batch go on from the narrow phase to the contact law
// on the same SIMD lanes. They are most of a settled bed's pairs, and one at
// a time, through a PairContact, stage() and a Staged record gathered back
// into lanes, their bookkeeping had been a quarter of its time.
//
// Every number is stage()'s and apply_laws()'s, by the same operations in the
// same order (-ffp-contract=off: core/lanes.hpp), so a pair gets the same bits
// on either path. The lanes not taken (apart, solved by the scalar solver, or
// padding) run through the law too, on numbers that are then dropped: the
// law's lanes never mix (contact_law.hpp), so they cannot change a taken one.
#include <algorithm>
#include <type_traits>

#include "contact/contact_law.hpp"
#include "core/lane_math.hpp"
#include "sim/shape_pair_forces.hpp"

namespace demix {

template <class Out>
unsigned ShapePairForces::law_on_lanes(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                                       const MaterialTable& m, const ShapeMember* members, Pair* pairs,
                                       const std::size_t* which, const std::uint8_t* swap, const TouchingLanes& t,
                                       double history_dt, Out* results, GroupLaws& laws) {
  using V3 = Vec3T<Lanes>;
  static_assert(kLanes <= 32, "the lanes taken are the bits of an unsigned");
  const int n = t.count;
  unsigned taken = 0;
  for (int l = 0; l < n; ++l)
    if (t.solved[l] && t.growth[l] < 1) taken |= 1u << l;
  if (taken == 0) return 0;
  // The padding lanes repeat the last pair, as touching_on_lanes's do.
  Pair* pair[kLanes];
  std::size_t mi[kLanes], mj[kLanes];  // the members' particle indices
  for (std::size_t l = 0; l < kLanes; ++l) {
    pair[l] = &pairs[which[std::min(static_cast<int>(l), n - 1)]];
    mi[l] = static_cast<std::size_t>(pair[l]->key >> 32);
    mj[l] = static_cast<std::size_t>(pair[l]->key & 0xffffffffu);
  }
  auto of = [](auto f) { return Lanes([&](auto l) { return f(static_cast<std::size_t>(l)); }); };
  // The contact in the pair's order: swapped() where the pair's i is the sphere.
  const Lanes swap_lanes = of([&](std::size_t l) { return swap[std::min(static_cast<int>(l), n - 1)] ? 1.0 : 0.0; });
  const LaneMask sphere_first = swap_lanes != 0;
  const V3 normal = select(sphere_first, -t.normal, t.normal);
  const V3 point_i = select(sphere_first, t.point_j, t.point_i), point_j = select(sphere_first, t.point_i, t.point_j);
  const V3 xi = gather_lanes([&](std::size_t l) { return &members[mi[l]].placed.centre; });
  const V3 xj = gather_lanes([&](std::size_t l) { return &members[mj[l]].placed.centre; });
  const Lanes reach = of([&](std::size_t l) { return members[mi[l]].radius + members[mj[l]].radius; });
  // The contact begins: its length scale (stage()).
  const Lanes was = of([&](std::size_t l) { return pair[l]->touching ? 1.0 : 0.0; });
  const Lanes kept = of([&](std::size_t l) { return pair[l]->length; });
  const Lanes start = dot(normal, xi - xj) / t.growth, floor = 1e-6 * reach;
  const Lanes length = select(was != 0, kept, select(start < floor, floor, start));  // std::max(start, floor)
  const Lanes delta = (1 - t.growth) * length;
  const Lanes mu = of([&](std::size_t l) { return pair[l]->warm.mu; });  // the solution's (touching_on_lanes)
  const Lanes kappa = length * mu * t.slope;
  const LawParams<Lanes>& law =
      laws.of(m, [&](std::size_t l) { return m.law_id(members[mi[l]].species, members[mj[l]].species); });
  const Lanes r_eq_i = of([&](std::size_t l) { return members[mi[l]].r_eq; });
  const Lanes r_eq_j = of([&](std::size_t l) { return members[mj[l]].r_eq; });
  // The contact radius: the volume-equivalent spheres' R* on the lanes
  // (shape_contact_radius's r_i r_j / (r_i + r_j), the same bits in either
  // order; both r_eq > 0, two particles); a species with a radius from the
  // curvatures, and Ai et al.'s rolling inertia, one lane at a time
  // (contact_radius, rolling_inertia).
  Lanes r_eff = r_eq_i * r_eq_j / (r_eq_i + r_eq_j);
  Lanes inertia_roll(0.0);
  bool curvature = false;
  for (std::size_t l = 0; l < kLanes; ++l) {
    const ShapeMember& owner = members[mi[l]].shaped ? members[mi[l]] : members[mj[l]];
    curvature = curvature || shapes[owner.species].contact_radius != ContactRadius::VolumeEquivalent;
  }
  if (curvature || any_lane(law.rolling_epsd)) {
    alignas(64) double radius[kLanes], inertia[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) {
      // The lanes not taken (apart, or solved by the scalar solver) get harmless numbers.
      const bool take = l < static_cast<std::size_t>(n) && (taken >> l & 1u);
      const Vec3 at_i{point_i.x[l], point_i.y[l], point_i.z[l]}, at_j{point_j.x[l], point_j.y[l], point_j.z[l]};
      const PairParams& pair_law = m.law(m.law_id(members[mi[l]].species, members[mj[l]].species));
      radius[l] = take ? contact_radius(p, b, shapes, members, mi[l], mj[l], at_i, at_j) : 1.0;
      inertia[l] = take ? rolling_inertia(p, pair_law, members, mi[l], mj[l], at_i, at_j) : 0.0;
    }
    r_eff = Lanes(radius, stdx::vector_aligned);
    inertia_roll = Lanes(inertia, stdx::vector_aligned);
  }
  const V3 ri = t.point - xi, rj = t.point - xj;
  const V3 vi = gather_lanes([&](std::size_t l) { return &members[mi[l]].v; });
  const V3 vj = gather_lanes([&](std::size_t l) { return &members[mj[l]].v; });
  const V3 spin_i = gather_lanes([&](std::size_t l) { return &members[mi[l]].omega; });
  const V3 spin_j = gather_lanes([&](std::size_t l) { return &members[mj[l]].omega; });
  const Lanes mass_i = of([&](std::size_t l) { return members[mi[l]].mass; });
  const Lanes mass_j = of([&](std::size_t l) { return members[mj[l]].mass; });
  ContactGeometryT<Lanes> g;
  g.normal = normal;
  g.overlap = delta * select(law.hertz, lane_exp(lane_log(kappa) * (2.0 / 3)), kappa);  // apply_laws()
  g.r_eff = r_eff;
  g.m_eff = mass_i * mass_j / (mass_i + mass_j);
  g.arm_i = Lanes(0.0);
  g.arm_j = Lanes(0.0);
  g.inertia_roll = inertia_roll;
  g.v_rel = (vi + cross(spin_i, ri)) - (vj + cross(spin_j, rj));
  g.omega_rel = spin_i - spin_j;
  ContactHistoryT<Lanes> h;
  h.tangential = gather_lanes([&](std::size_t l) { return &pair[l]->history.tangential; });
  h.rolling = gather_lanes([&](std::size_t l) { return &pair[l]->history.rolling; });
  const ContactResultT<Lanes> r = evaluate_contact(law, g, h, history_dt);
  // The normal force at the midway point, the tangential at the contact point.
  const V3 fn = normal * dot(r.force, normal), ft = r.force - fn;
  const V3 torque_i = r.torque_i + cross(t.midway - xi, fn) + cross(ri, ft);
  const V3 torque_j = r.torque_j - cross(t.midway - xj, fn) - cross(rj, ft);
  const Lanes overlap_ratio = t.overlap / lane_min(r_eq_i, r_eq_j);
  auto at = [](const V3& v, std::size_t l) { return Vec3{v.x[l], v.y[l], v.z[l]}; };
  for (std::size_t l = 0; l < static_cast<std::size_t>(n); ++l) {
    if (!(taken >> l & 1u)) continue;
    Pair& q = *pair[l];
    q.length = length[l];
    q.touching = 1;
    q.history = {at(h.tangential, l), at(h.rolling, l)};
    Out& out = results[which[l]];
    out.force = at(r.force, l);
    out.torque_i = at(torque_i, l);
    out.torque_j = at(torque_j, l);
    out.overlap_ratio = overlap_ratio[l];
    out.touching = 1;
    if constexpr (std::is_same_v<Out, Detail>) {
      out.normal_force = r.normal_force[l];
      out.point = at(t.point, l);
      out.normal = at(normal, l);
    }
  }
  return taken;
}

template unsigned ShapePairForces::law_on_lanes<ShapePairForces::Result>(
    const Particles&, const Bodies&, const std::vector<SpeciesShape>&, const MaterialTable&, const ShapeMember*, Pair*,
    const std::size_t*, const std::uint8_t*, const TouchingLanes&, double, Result*, GroupLaws&);
template unsigned ShapePairForces::law_on_lanes<ShapePairForces::Detail>(
    const Particles&, const Bodies&, const std::vector<SpeciesShape>&, const MaterialTable&, const ShapeMember*, Pair*,
    const std::size_t*, const std::uint8_t*, const TouchingLanes&, double, Detail*, GroupLaws&);

}  // namespace demix
