#include "walls/motion.hpp"

#include <cmath>
#include <numbers>

namespace demix {

const char* to_string(MotionType t) {
  switch (t) {
    case MotionType::Fixed: return "fixed";
    case MotionType::Translation: return "translation";
    case MotionType::Rotation: return "rotation";
    case MotionType::Vibration: return "vibration";
    case MotionType::Conveyor: return "conveyor";
  }
  return "?";
}

double Motion::amplitude_from_gamma(double gamma, double frequency, double g) {
  const double w = 2 * std::numbers::pi * frequency;
  return gamma * g / (w * w);
}

Pose pose_at(const Motion& m, double t) {
  Pose p;
  const double s = std::max(0.0, t - m.start_time);
  switch (m.type) {
    case MotionType::Fixed: break;
    case MotionType::Translation:
      p.displacement = m.velocity * s;
      p.velocity = m.velocity;
      break;
    case MotionType::Rotation:
      p.angle = m.omega * s;
      p.angular_velocity = m.axis * m.omega;
      break;
    case MotionType::Vibration: {
      const double w = 2 * std::numbers::pi * m.frequency;
      p.displacement = m.axis * (m.amplitude * std::sin(w * s));
      p.velocity = m.axis * (m.amplitude * w * std::cos(w * s));
      break;
    }
    case MotionType::Conveyor: p.surface_velocity = m.velocity; break;
  }
  return p;
}

}  // namespace demix
