#pragma once
// Motion laws for walls. A motion gives, at time t after it started, the wall's
// displacement d(t), its rotation angle theta(t) about an axis through a pivot,
// and the matching velocities; a conveyor instead gives its surface a
// tangential velocity without moving the geometry.
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace demix {

enum class MotionType { Fixed, Translation, Rotation, Vibration, Conveyor, Table };

// A motion given as a time table: displacement (and optionally a rotation
// angle about the motion's axis through its pivot) at given times, linearly
// interpolated, held at the last row after the end.
struct MotionTable {
  std::string file;
  std::vector<double> time;   // s, strictly increasing, from 0 (the motion's start)
  std::vector<Vec3> displacement;  // m
  std::vector<double> angle;  // rad (empty: no rotation)
};

const char* to_string(MotionType t);

struct Motion {
  MotionType type = MotionType::Fixed;
  Vec3 velocity;         // Translation: constant velocity; Rotation: velocity of the pivot
                         // (a rotation plus a translation); Conveyor: surface velocity (m/s)
  Vec3 axis{0, 0, 1};    // Rotation: unit axis; Vibration: unit direction
  Vec3 pivot;            // Rotation: a point on the axis
  double omega = 0;      // Rotation: angular velocity, rad/s (right-hand rule about axis)
  double amplitude = 0;  // Vibration: A in Z = A sin(2 pi f t), m
  double frequency = 0;  // Vibration: f, Hz
  double start_time = 0; // simulated time at which the motion began
  int table = -1;        // Table: index into the simulation's motion tables

  // Vibration given by its dimensionless intensity Gamma = 4 pi^2 A f^2 / g.
  static double amplitude_from_gamma(double gamma, double frequency, double g = 9.81);
};

struct Pose {
  Vec3 displacement;     // d(t)
  double angle = 0;      // theta(t) about motion.axis through motion.pivot (+d)
  Vec3 velocity;         // d'(t)
  Vec3 angular_velocity; // theta'(t) * axis
  Vec3 surface_velocity; // conveyor belt speed
};

// `tables` holds the motion tables a Table motion refers to.
Pose pose_at(const Motion& m, double t, const std::vector<MotionTable>& tables = {});

}  // namespace demix
