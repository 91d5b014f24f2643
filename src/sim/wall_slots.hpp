#pragma once
// Contact history of particles against one wall primitive, or against one of
// a mesh wall's contact slots, indexed by particle slot. It follows the
// particles when they are added, removed or renumbered.
#include <cstdint>
#include <vector>

#include "contact/contact_geometry.hpp"

namespace demix {

struct WallSlot {
  std::vector<ContactHistory> hist;
  std::vector<std::uint8_t> touching;  // 1 while the contact is live (its history counts)
  std::vector<Vec3> normal;            // mesh slots: the contact's normal, to match it next step

  explicit WallSlot(std::size_t n = 0) : hist(n), touching(n, 0), normal(n) {}
  void forget(std::size_t i) {
    hist[i] = ContactHistory{};
    touching[i] = 0;
  }
  void add_particle() {
    hist.push_back({});
    touching.push_back(0);
    normal.push_back({});
  }
  // Old slot i goes to map[i] (-1: removed), order kept.
  void compact(const std::vector<std::int64_t>& map) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < map.size(); ++i)
      if (map[i] >= 0) {
        hist[n] = hist[i];
        normal[n] = normal[i];
        touching[n++] = touching[i];
      }
    hist.resize(n);
    touching.resize(n);
    normal.resize(n);
  }
  // New slot k takes old slot order[k].
  void reorder(const std::vector<std::int64_t>& order) {
    const auto h = hist;
    const auto t = touching;
    const auto s = normal;
    for (std::size_t k = 0; k < order.size(); ++k) {
      hist[k] = h[order[k]];
      touching[k] = t[order[k]];
      normal[k] = s[order[k]];
    }
  }
};

// A particle's n contacts with a mesh wall matched to the wall's K contact
// slots (slot_of[c]: contact c's): a slot in use whose normal is within about
// 37 degrees of the contact's carries its history on (the closest of them);
// otherwise a free slot; every slot taken, the first unclaimed one. A slot in
// use that no contact claimed is forgotten. Contact: anything with a unit
// `normal` in the wall's frame.
template <int K, class Contact>
void match_slots(WallSlot* slots, std::size_t i, const Contact* found, int n, int* slot_of) {
  bool claimed[K] = {};
  for (int c = 0; c < n; ++c) {
    int best = -1;
    double best_dot = 0.8;
    for (int s = 0; s < K; ++s) {
      if (claimed[s] || !slots[s].touching[i]) continue;
      const double d = dot(slots[s].normal[i], found[c].normal);
      if (d > best_dot) {
        best_dot = d;
        best = s;
      }
    }
    for (int s = 0; s < K && best < 0; ++s)
      if (!claimed[s] && !slots[s].touching[i]) best = s;
    for (int s = 0; s < K && best < 0; ++s)
      if (!claimed[s]) best = s;
    claimed[best] = true;
    slot_of[c] = best;
  }
  for (int s = 0; s < K; ++s)
    if (!claimed[s] && slots[s].touching[i]) slots[s].forget(i);
}

}  // namespace demix
