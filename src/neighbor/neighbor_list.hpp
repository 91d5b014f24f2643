#pragma once
// Verlet neighbour list over a hierarchy of cell grids, with the contact
// history of each pair stored beside the pair.
//
// Particles are grouped into size levels (radii within a factor `level_ratio`
// of each other share a level); each level has its own cell grid with cells of
// one largest diameter plus the skin. A particle searches its own level and
// every level of smaller particles, so a large particle scans many small cells
// but a small particle never scans a huge neighbourhood: the cost stays close
// to the monodisperse cost for size ratios up to 10 and beyond (the scheme of
// Ogarko & Luding 2012, "A fast multilevel algorithm for contact detection of
// arbitrarily polydisperse objects").
//
// The list is a half list in compressed-row form: row i holds the j > i within
// r_i + r_j + skin, sorted by j. It is rebuilt when any particle has moved more
// than half the skin since the last build (then no pair can have come into
// contact unseen).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "contact/contact_geometry.hpp"
#include "io/binary_io.hpp"
#include "state/particles.hpp"

namespace demix {

class NeighborList {
 public:
  explicit NeighborList(double skin = 0, double level_ratio = 3.0) : skin_(skin), level_ratio_(level_ratio) {}

  // A smaller skin than at the build leaves the particles as far from their
  // places at the build as the larger one allowed: the blocks' margin keeps
  // the largest skin since the build (block_may_reach).
  void set_skin(double s) {
    skin_ = s;
    box_skin_ = std::max(box_skin_, s);
  }
  double skin() const { return skin_; }

  // Rebuild from current positions; the history of pairs that stay in the list
  // is carried over, new pairs start with zero history.
  // Threads share the search; the list is the same for any number.
  void build(const Particles& p, int threads = 1);
  bool needs_rebuild(const Particles& p, int threads = 1) const;
  // The same rule in two parts, for a caller that checks positions as it
  // moves them (the time step's drift: one pass over the positions, not two).
  // covers: the list was built for these particles; moved_too_far: particle i,
  // now at x, has moved more than half the skin since the build.
  bool covers(const Particles& p) const { return valid_ && x_at_build_.size() == p.size(); }
  bool moved_too_far(std::size_t i, const Vec3& x) const { return norm2(x - x_at_build_[i]) > moved_limit2(); }
  // The rule's parts for a loop the compiler vectorises: the positions at the
  // build, and the squared distance beyond which a particle moved too far.
  const Vec3* positions_at_build() const { return x_at_build_.data(); }
  double moved_limit2() const { return 0.25 * skin_ * skin_; }
  // Particles were compacted (removed); old_to_new maps slots (-1 = removed).
  // Keeps histories and forces a rebuild.
  void remap(const std::vector<std::int64_t>& old_to_new);
  // The same without a rebuild: the removed particles' pairs leave the list,
  // which stays valid for the others. Returns false, and changes nothing,
  // when it cannot (the list did not cover the store, or a particle is not a
  // sphere): then remap. p: the store after the compaction.
  bool compact(const std::vector<std::int64_t>& old_to_new, const Particles& p);
  void invalidate() { valid_ = false; }
  // Particles first_new .. size-1 were appended to the store since the list
  // was built or last appended to (an insertion): their pairs join the list,
  // with the rows' order and every pair's history kept, and their places now
  // count as their places at the build. Returns false, and changes nothing,
  // when it cannot (the list is not valid for the old particles, a new
  // particle belongs to a rigid body or is not a sphere, or the batch is large
  // enough that a rebuild costs less): then the caller rebuilds.
  bool append(const Particles& p, std::size_t first_new, int threads = 1);
  std::uint64_t appends() const { return appends_; }
  bool valid() const { return valid_; }

  // Where the particles can be now, by blocks of kBoxBlock rows: a build keeps
  // each block's box of positions and its largest radius, and while the list
  // stays valid no particle is more than half the skin from its place at the
  // build. Rows 0 .. boxed_rows() - 1 are in blocks (none after a compaction
  // or a renumbering, until the next build; appended rows never are).
  // block_may_reach(b, lo, hi, pad): may a sphere of block b come within pad
  // of the box lo..hi (false only when none can)? A scan for the particles
  // near a region then skips the blocks that cannot be (insertion's).
  static constexpr std::size_t kBoxBlock = 256;
  std::size_t boxed_rows() const { return valid_ && !has_pending_ ? grid_rows_ : 0; }
  bool block_may_reach(std::size_t b, const Vec3& lo, const Vec3& hi, double pad) const {
    // A thousandth more than half the largest skin since the build: rounding
    // in the rule's squares.
    const double m = pad + block_rmax_[b] + 0.5005 * box_skin_;
    const Vec3& bl = block_lo_[b];
    const Vec3& bh = block_hi_[b];
    return bl.x - m <= hi.x && bh.x + m >= lo.x && bl.y - m <= hi.y && bh.y + m >= lo.y && bl.z - m <= hi.z &&
           bh.z + m >= lo.z;
  }

  std::size_t rows() const { return row_start_.empty() ? 0 : row_start_.size() - 1; }
  std::size_t pair_count() const { return col_.size(); }
  const std::vector<std::int32_t>& row_start() const { return row_start_; }
  const std::vector<std::int32_t>& col() const { return col_; }
  // Pair k's first member: the row it lies in. With it the pair loop walks
  // the pairs as one sequence, not row by row (see pair_forces.cpp).
  const std::vector<std::int32_t>& first() const { return first_; }
  // Contact history per pair, in two arrays: the tangential spring of every
  // contact and the rolling spring (rolling model C only). Split because the
  // pair loop waits on memory: a run without rolling springs never loads
  // their half (one pair's history was 48 bytes, of which it used 24).
  std::vector<Vec3>& tangential() { return tangential_; }
  std::vector<Vec3>& rolling() { return rolling_; }
  ContactHistory history(std::size_t k) const { return {tangential_[k], rolling_[k]}; }
  void set_history(std::size_t k, const ContactHistory& h) {
    tangential_[k] = h.tangential;
    rolling_[k] = h.rolling;
  }
  std::size_t history_size() const { return tangential_.size(); }
  // 1 while the pair touches (its history is live), per pair.
  std::vector<std::uint8_t>& touching() { return touching_; }
  const std::vector<std::uint8_t>& touching() const { return touching_; }
  std::uint64_t builds() const { return builds_; }
  // The pairs within reach with a particle that is not a sphere (a
  // superquadric), as keys (i << 32 | j, i < j), ascending: not in the rows
  // above; the shape path (sim/shape_pair_forces.hpp) evaluates them.
  const std::vector<std::uint64_t>& shape_pairs() const { return shape_pairs_; }
  // Exact state for checkpoints: a restored list continues bit for bit.
  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);
  int levels() const { return levels_; }

 private:
  struct Carried {
    std::uint64_t key;
    ContactHistory h;
  };
  // One size level's cell grid: particles by cell (counting sort), cells of
  // the level's largest diameter plus the skin; positions outside the box
  // fall in its edge cells (clamped, so a range of positions maps to a range
  // of cells, and a search by range misses no one).
  struct CellGrid {
    double cell = 0;
    Vec3 lo;
    int nx = 1, ny = 1, nz = 1;
    double rmax = 0;
    std::vector<std::int32_t> start, items;

    int clampi(double v, int n) const { return std::clamp(static_cast<int>(std::floor(v / cell)), 0, n - 1); }
    int cx(double v) const { return clampi(v - lo.x, nx); }
    int cy(double v) const { return clampi(v - lo.y, ny); }
    int cz(double v) const { return clampi(v - lo.z, nz); }
    std::size_t index(int ix, int iy, int iz) const { return (std::size_t(iz) * ny + iy) * nx + ix; }
  };
  // append's search for the pairs of particle j (one of the new) among
  // particles 0 .. grid_rows_ - 1, through the last build's grids.
  void pairs_through_grids(const Particles& p, std::size_t j, std::vector<std::uint64_t>& out) const;
  // The pairs with a history, under the numbers of old_to_new (-1: gone), by key.
  std::vector<Carried> extract(const std::vector<std::int64_t>& old_to_new) const;

  double skin_;
  double level_ratio_;
  bool valid_ = false;
  int levels_ = 0;
  std::vector<std::int32_t> row_start_, col_, first_;
  void fill_first();
  std::vector<Vec3> tangential_, rolling_;
  std::vector<std::uint8_t> touching_;
  std::vector<Vec3> x_at_build_;
  mutable std::vector<char> moved_;  // needs_rebuild's per-chunk answers
  std::vector<Carried> pending_;
  // The last build's rows, set aside while the next build carries their
  // histories over, and the search's buffers (pairs per slab of cells, then
  // sorted): kept, so a rebuild allocates nothing once the sizes settle.
  std::vector<std::int32_t> old_row_start_, old_col_;
  std::vector<Vec3> old_tangential_, old_rolling_;
  std::vector<std::vector<std::uint64_t>> found_;
  std::vector<std::uint64_t> sorted_;
  std::vector<std::vector<std::int32_t>> row_counts_;  // the sort's rows per thread
  std::vector<std::uint64_t> shape_pairs_;
  // A build's particles by level and cell, and their positions and radii in
  // cell order (kept: fresh, they cost page faults at every build).
  struct Packed {
    double x, y, z, r;
  };
  std::vector<int> level_of_;
  std::vector<std::size_t> cell_of_;
  std::vector<Vec3> block_lo_, block_hi_;  // the build's box of each block of kBoxBlock rows
  std::vector<double> block_rmax_;         // and its largest radius
  double box_skin_ = 0;                    // the largest skin since the build
  std::vector<std::vector<Packed>> packed_;
  // The last build's grids, kept for append: they index particles
  // 0 .. grid_rows_ - 1 at their places at the build. A compaction
  // renumbers the particles, and a checkpoint does not hold them: then
  // grid_rows_ is 0 and append tests every particle (same pairs, slower).
  std::vector<CellGrid> grids_;
  std::size_t grid_rows_ = 0;
  bool has_pending_ = false;
  std::uint64_t builds_ = 0;
  std::uint64_t appends_ = 0;  // not in checkpoints: a count for the curious
  // append's brute-force test: new particles times all particles, beyond which
  // a rebuild is cheaper.
  static constexpr double kAppendLimit = 1e6;
};

// All pairs (i < j) with |x_i - x_j| < r_i + r_j + skin, by brute force: the
// oracle for the tests.
std::vector<std::pair<int, int>> brute_force_pairs(const Particles& p, double skin);

}  // namespace demix
