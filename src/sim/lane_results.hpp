#pragma once
// The results of a batch of contacts evaluated on SIMD lanes (PairBatch,
// WallBatch): each group's force and torques stored lane by lane, to be added
// to the bodies afterwards in staging order, and the largest overlap ratio.
#include <cstddef>

#include "contact/contact_geometry.hpp"
#include "core/lanes.hpp"

namespace demix {

template <std::size_t N>
class LaneResults {
 public:
  // Stores group c .. c + kLanes - 1 (c a multiple of kLanes).
  void store(std::size_t c, const ContactResultT<Lanes>& r, const Lanes& overlap_ratio) {
    r.force.x.copy_to(fx_ + c, stdx::element_aligned);
    r.force.y.copy_to(fy_ + c, stdx::element_aligned);
    r.force.z.copy_to(fz_ + c, stdx::element_aligned);
    r.torque_i.x.copy_to(tix_ + c, stdx::element_aligned);
    r.torque_i.y.copy_to(tiy_ + c, stdx::element_aligned);
    r.torque_i.z.copy_to(tiz_ + c, stdx::element_aligned);
    r.torque_j.x.copy_to(tjx_ + c, stdx::element_aligned);
    r.torque_j.y.copy_to(tjy_ + c, stdx::element_aligned);
    r.torque_j.z.copy_to(tjz_ + c, stdx::element_aligned);
    // A padded lane repeats a real contact, so it cannot raise the maximum.
    ratio_max_ = select(ratio_max_ < overlap_ratio, overlap_ratio, ratio_max_);
  }

  Vec3 force(std::size_t c) const { return {fx_[c], fy_[c], fz_[c]}; }
  Vec3 torque_i(std::size_t c) const { return {tix_[c], tiy_[c], tiz_[c]}; }
  Vec3 torque_j(std::size_t c) const { return {tjx_[c], tjy_[c], tjz_[c]}; }
  // The largest overlap / smaller radius of every contact stored so far.
  double max_overlap_ratio() const {
    double m = 0;
    for (std::size_t l = 0; l < kLanes; ++l) m = std::max(m, double(ratio_max_[l]));
    return m;
  }

 private:
  double fx_[N], fy_[N], fz_[N];
  double tix_[N], tiy_[N], tiz_[N];
  double tjx_[N], tjy_[N], tjz_[N];
  Lanes ratio_max_ = 0.0;
};

}  // namespace demix
