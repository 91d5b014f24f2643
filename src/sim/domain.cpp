#include "sim/domain.hpp"

namespace demix {

std::vector<std::int64_t> Domain::remove_escaped(Particles& p, Bodies& b, bool spheres_may_have_left) {
  last_removed_.clear();
  if (!box_) return {};
  // Every step: look first, and allocate only when a particle has left.
  std::size_t first = spheres_may_have_left ? 0 : p.size();
  while (first < p.size() && (p.body[first] >= 0 || box_->contains(p.x[first]))) ++first;
  std::size_t first_body = 0;
  while (first_body < b.size() && box_->contains(b.x[first_body])) ++first_body;
  if (first == p.size() && first_body == b.size()) return {};
  std::vector<char> keep_body(b.size(), 1);
  for (std::size_t k = first_body; k < b.size(); ++k)
    if (!box_->contains(b.x[k])) {
      keep_body[k] = 0;
      last_removed_.push_back({b.id[k], b.x[k]});
    }
  std::vector<char> keep(p.size(), 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] >= 0) {
      keep[i] = keep_body[p.body[i]];
    } else if (i >= first && !box_->contains(p.x[i])) {
      keep[i] = 0;
      last_removed_.push_back({p.id[i], p.x[i]});
      ++lost_;
    }
  }
  auto map = p.compact(keep);
  if (first_body < b.size()) {
    const auto body_map = b.compact(keep_body);
    lost_ += keep_body.size() - b.size();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.body[i] >= 0) p.body[i] = static_cast<std::int32_t>(body_map[p.body[i]]);
  }
  return map;
}

}  // namespace demix
