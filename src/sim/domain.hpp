#pragma once
// The region the particles live in. A particle that leaves the domain box
// (a discharged silo's outflow, a chute's end) is removed after the drift;
// without a box nothing is removed. Periodic directions, when they come,
// belong here too: they are another answer to "a particle crossed the
// domain's face".
#include <cstdint>
#include <optional>
#include <vector>

#include "io/binary_io.hpp"
#include "state/bodies.hpp"
#include "state/particles.hpp"

namespace demix {

struct Box {
  Vec3 lo, hi;
  bool contains(const Vec3& x) const {
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  }
};

class Domain {
 public:
  struct Removed {
    std::int64_t id;
    Vec3 x;
  };

  void set_box(std::optional<Box> b) { box_ = b; }
  // Removes the particles outside the box (slots compacted, order kept); a
  // rigid body leaves, with its particles, when its centre of mass does.
  // Returns the old-to-new slot map (-1: removed) when any left, else an
  // empty map: the parts that keep per-particle state remap by it. Bodies
  // are compacted too, and the particles' body indices follow.
  // spheres_may_have_left: false when the drift found every free particle
  // inside the box (SphereVerlet::spheres_left), which spares the scan.
  std::vector<std::int64_t> remove_escaped(Particles& p, Bodies& b, bool spheres_may_have_left = true);
  const Box* box() const { return box_ ? &*box_ : nullptr; }
  // Particles removed by the last call, and by all calls.
  const std::vector<Removed>& last_removed() const { return last_removed_; }
  std::size_t lost() const { return lost_; }

  void save(BinaryWriter& w) const { w.put(lost_); }
  void load(BinaryReader& r) { r.get(lost_); }

 private:
  std::optional<Box> box_;
  std::size_t lost_ = 0;
  std::vector<Removed> last_removed_;
};

}  // namespace demix
