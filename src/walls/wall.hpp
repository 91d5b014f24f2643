#pragma once
// Analytic walls. A wall is made of primitives (a box has six faces) that share
// one species and one motion. Each primitive answers one question: given a
// sphere (centre in the wall's own frame, radius), is it in contact, and with
// what normal, overlap and contact point? Each primitive keeps its own contact
// history per particle, so a sphere in a box corner has two contacts.
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "walls/mesh_surface.hpp"
#include "walls/motion.hpp"

namespace demix {

enum class PrimitiveKind {
  Plane,      // infinite, one-sided: particles live on the side the normal points to
  Rectangle,  // bounded plate, two-sided, edges rounded (closest point)
  Disk,       // bounded plate, two-sided, rim rounded
  Cylinder,   // lateral surface, optionally bounded along its axis; inside or outside
  Cone,       // frustum lateral surface, inside; rims rounded
  BoxFace,    // one-sided plane limited to the face's rectangle
};

struct Primitive {
  PrimitiveKind kind = PrimitiveKind::Plane;
  Vec3 point;            // plane/rect/disk centre, cylinder/cone axis point
  Vec3 normal{0, 0, 1};  // plane normal, or unit axis for cylinder/cone
  Vec3 u, v;             // rectangle/box-face in-plane unit axes
  double half_u = 0, half_v = 0;
  double radius = 0;                      // disk, cylinder
  double s_min = -1e300, s_max = 1e300;   // cylinder extent along its axis
  double s0 = 0, r0 = 0, s1 = 0, r1 = 0;  // cone: radius r0 at axial s0, r1 at s1
  bool inside = true;                     // cylinder: particles inside
};

struct WallContact {
  Vec3 normal;  // from the wall towards the particle centre, unit
  double overlap;
  Vec3 point;  // contact point on the wall surface
};

std::optional<WallContact> touch(const Primitive& prim, const Vec3& x, double r);

struct Wall {
  std::string name;
  int species = 0;
  std::vector<Primitive> primitives;
  // A triangle-mesh wall (STL geometry, built-in devices) has a surface here
  // and no primitives; it keeps up to kMeshSlots contacts per particle.
  std::shared_ptr<const MeshSurface> mesh;
  static constexpr int kMeshSlots = 4;
  // Normal force on each mesh triangle in the last step (N), for the wall's
  // normal-stress output.
  std::vector<double> triangle_force;
  Motion motion;
  bool active = true;
  Pose pose;  // refreshed every step from motion (set_pose)
  // The pose, and the cosine and sine of its angle: a rotating wall turns
  // every point it maps by them, and two library calls per point were 8 % of
  // the drum benchmark's run.
  void set_pose(const Pose& p) {
    pose = p;
    trig_angle_ = p.angle;
    cos_angle_ = std::cos(p.angle);
    sin_angle_ = std::sin(p.angle);
  }

  Vec3 force;   // total contact force on the wall this step
  Vec3 torque;  // about the wall's reference point (pivot + displacement)

  // Frame changes between the wall's own frame and the world frame.
  // to_local is here, inline, for the candidate-list builds that map every
  // particle into every mesh wall's frame.
  Vec3 to_local(const Vec3& x) const {
    const Vec3 c = motion.pivot;
    Vec3 rel = x - pose.displacement - c;
    if (pose.angle != 0) {
      // cos(-a) = cos(a), sin(-a) = -sin(a): exactly so in IEEE arithmetic and
      // the C library, so this is rotate(rel, axis, -angle) to the bit.
      double co, si;
      angle_trig(co, si);
      rel = rotate(rel, motion.axis, co, -si);
    }
    return c + rel;
  }
  Vec3 dir_to_world(const Vec3& d) const;
  Vec3 to_world(const Vec3& p) const;
  Vec3 reference_point() const { return motion.pivot + pose.displacement; }
  // Make the current pose the wall's geometry (primitives moved into place,
  // pivot moved with the displacement, pose reset), so a new motion starts
  // from where the wall is now.
  void bake_pose();
  // cos and sin of pose.angle: those set_pose kept, or (the pose written
  // directly) computed now.
  void angle_trig(double& c, double& s) const {
    if (pose.angle == trig_angle_) {
      c = cos_angle_;
      s = sin_angle_;
    } else {
      c = std::cos(pose.angle);
      s = std::sin(pose.angle);
    }
  }
  double trig_angle_ = 0, cos_angle_ = 1, sin_angle_ = 0;  // set_pose's
  // Contact-history slots this wall needs per particle.
  std::size_t slots() const { return primitives.size() + (mesh ? kMeshSlots : 0); }
  // Velocity of the wall material at world point p (plus conveyor speed).
  Vec3 velocity_at(const Vec3& p) const;
};

// Builders for the shapes users name in scenario files.
Primitive make_plane(Vec3 point, Vec3 normal);
Primitive make_rectangle(Vec3 centre, Vec3 normal, Vec3 u, double half_u, double half_v);
Primitive make_disk(Vec3 centre, Vec3 normal, double radius);
Primitive make_cylinder(Vec3 axis_point, Vec3 axis, double radius, double s_min, double s_max, bool inside);
Primitive make_cone(Vec3 axis_point, Vec3 axis, double s0, double r0, double s1, double r1);
// Axis-aligned box seen from inside; `open` lists faces left out ("+z", "-x", ...).
std::vector<Primitive> make_box(Vec3 lo, Vec3 hi, const std::vector<std::string>& open);

}  // namespace demix
