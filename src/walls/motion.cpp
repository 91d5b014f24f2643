#include "walls/motion.hpp"

#include <algorithm>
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
    case MotionType::Table: return "table";
  }
  return "?";
}

double Motion::amplitude_from_gamma(double gamma, double frequency, double g) {
  const double w = 2 * std::numbers::pi * frequency;
  return gamma * g / (w * w);
}

Pose pose_at(const Motion& m, double t, const std::vector<MotionTable>& tables) {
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
      p.displacement = m.velocity * s;  // a moving pivot: rotation plus translation
      p.velocity = m.velocity;
      break;
    case MotionType::Vibration: {
      const double w = 2 * std::numbers::pi * m.frequency;
      p.displacement = m.axis * (m.amplitude * std::sin(w * s));
      p.velocity = m.axis * (m.amplitude * w * std::cos(w * s));
      break;
    }
    case MotionType::Conveyor: p.surface_velocity = m.velocity; break;
    case MotionType::Table: {
      if (m.table < 0 || m.table >= static_cast<int>(tables.size())) break;
      const MotionTable& tb = tables[m.table];
      const auto& ts = tb.time;
      if (ts.empty()) break;
      if (s >= ts.back() || ts.size() == 1) {  // held at the last row
        p.displacement = tb.displacement.back();
        if (!tb.angle.empty()) p.angle = tb.angle.back();
        break;
      }
      const std::size_t k =
          static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), s) - ts.begin()) - 1;
      const double span = ts[k + 1] - ts[k], f = (s - ts[k]) / span;
      p.displacement = tb.displacement[k] * (1 - f) + tb.displacement[k + 1] * f;
      p.velocity = (tb.displacement[k + 1] - tb.displacement[k]) / span;
      if (!tb.angle.empty()) {
        p.angle = tb.angle[k] * (1 - f) + tb.angle[k + 1] * f;
        p.angular_velocity = m.axis * ((tb.angle[k + 1] - tb.angle[k]) / span);
      }
      break;
    }
  }
  return p;
}

}  // namespace demix
