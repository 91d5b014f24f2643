#pragma once
// The results of a batch of contacts evaluated on SIMD lanes (PairBatch,
// WallBatch): each group's force and torques stored lane by lane, to be added
// to the bodies afterwards in staging order, and the largest overlap ratio.
#include <algorithm>
#include <cstddef>

#include "contact/contact_geometry.hpp"
#include "core/lanes.hpp"

namespace demix {

template <std::size_t N>
class LaneResults {
 public:
  // Stores group c .. c + kLanes - 1 (c a multiple of kLanes), with each
  // contact's overlap and the radius its overlap ratio refers to (positive).
  void store(std::size_t c, const ContactResultT<Lanes>& r, const Lanes& overlap, const Lanes& radius) {
    r.force.x.copy_to(fx_ + c, stdx::element_aligned);
    r.force.y.copy_to(fy_ + c, stdx::element_aligned);
    r.force.z.copy_to(fz_ + c, stdx::element_aligned);
    r.torque_i.x.copy_to(tix_ + c, stdx::element_aligned);
    r.torque_i.y.copy_to(tiy_ + c, stdx::element_aligned);
    r.torque_i.z.copy_to(tiz_ + c, stdx::element_aligned);
    r.torque_j.x.copy_to(tjx_ + c, stdx::element_aligned);
    r.torque_j.y.copy_to(tjy_ + c, stdx::element_aligned);
    r.torque_j.z.copy_to(tjz_ + c, stdx::element_aligned);
    // Each lane keeps its contact of largest overlap / radius, compared without
    // dividing (a / b > c / d as a d > c b, radii being positive): a division
    // per group of contacts was a sixth of the law's divisions. A padded lane
    // repeats a real contact, so it cannot raise the maximum.
    const LaneMask larger = overlap * best_radius_ > best_overlap_ * radius;
    best_overlap_ = select(larger, overlap, best_overlap_);
    best_radius_ = select(larger, radius, best_radius_);
  }

  Vec3 force(std::size_t c) const { return {fx_[c], fy_[c], fz_[c]}; }
  Vec3 torque_i(std::size_t c) const { return {tix_[c], tiy_[c], tiz_[c]}; }
  Vec3 torque_j(std::size_t c) const { return {tjx_[c], tjy_[c], tjz_[c]}; }
  // The largest overlap / smaller radius of every contact stored so far.
  double max_overlap_ratio() const {
    double m = 0;
    for (std::size_t l = 0; l < kLanes; ++l) m = std::max(m, double(best_overlap_[l]) / double(best_radius_[l]));
    return m;
  }

 private:
  double fx_[N], fy_[N], fz_[N];
  double tix_[N], tiy_[N], tiz_[N];
  double tjx_[N], tjy_[N], tjz_[N];
  Lanes best_overlap_ = 0.0, best_radius_ = 1.0;
};

}  // namespace demix
