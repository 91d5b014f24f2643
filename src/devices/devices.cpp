// What every device shares: the fill region, lookup by name, translation.
#include "devices/devices.hpp"

namespace demix::devices {

Vec3 FillRegion::centre() const {
  if (is_box) return (lo + hi) * 0.5;
  return base + axis * (0.5 * height);
}

Region FillRegion::to_region() const {
  Region r;
  r.kind = is_box ? Region::Kind::Box : Region::Kind::Cylinder;
  r.lo = lo;
  r.hi = hi;
  r.base = base;
  r.axis = axis;
  r.radius = radius;
  r.height = height;
  return r;
}

const DeviceWall* Device::wall(std::string_view wall_name) const {
  for (const auto& w : walls)
    if (w.name == wall_name) return &w;
  return nullptr;
}

void translate(Device& device, const Vec3& offset) {
  for (auto& w : device.walls) {
    for (auto& v : w.mesh.vertices) v += offset;
    if (w.role == "rotor") w.axis_point += offset;
  }
  auto move_region = [&](FillRegion& r) {
    r.lo += offset;
    r.hi += offset;
    r.base += offset;
  };
  move_region(device.fill);
  if (device.feed) move_region(*device.feed);
  if (device.outlet) device.outlet->point += offset;
  for (auto& e : device.enclosures) {
    e.interior_point += offset;
    for (auto& o : e.openings)
      for (auto& p : o.rim) p += offset;
  }
}

}  // namespace demix::devices
