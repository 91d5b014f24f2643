#include "fill/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "fmt/format.h"
#include "neighbor/neighbor_list.hpp"

namespace demix {
namespace {

double volume_of(double d) { return std::numbers::pi / 6 * d * d * d; }

// Share of the mixture's solid volume taken by each component.
std::vector<double> volume_shares(const InsertSpec& spec, const MaterialTable& mat) {
  std::vector<double> s;
  for (const auto& c : spec.components) {
    const double rho = mat.species(c.species).density;
    s.push_back(spec.basis == FractionBasis::Mass ? c.fraction / rho : c.fraction * c.size.mean_volume());
  }
  const double total = std::accumulate(s.begin(), s.end(), 0.0);
  for (double& x : s) x /= total;
  return s;
}

void sort_largest_first(std::vector<PlannedParticle>& plan) {
  std::stable_sort(plan.begin(), plan.end(),
                   [](const PlannedParticle& a, const PlannedParticle& b) { return a.diameter > b.diameter; });
}

// Draw particles of one component until their total volume reaches `due`
// (within half a particle); `due` keeps the remainder.
void draw_volume(const InsertSpec& spec, int c, double& due, Rng& rng, std::vector<PlannedParticle>& out) {
  for (;;) {
    const double d = spec.components[c].size.sample(rng);
    const double v = volume_of(d);
    if (due < 0.5 * v) return;  // stopping here is closer to the target than adding
    out.push_back({c, d});
    due -= v;
  }
}

// Why a sphere found no place, in words a user can act on: the region is
// smaller than the sphere; walls shut most of it off (nine tries in ten
// touched a wall); or the region is full, which is random sequential
// addition's jamming, the remedies of which include more `attempts`.
std::string insertion_failure(const InsertSpec& spec, const Simulation& sim, std::size_t placed, std::size_t planned,
                              double diameter, bool fits, long tries, long attempts, const std::vector<long>& by_wall) {
  const std::string head = fmt::format("insertion '{}': placed {} of {} particles, then", spec.name, placed, planned);
  if (!fits)
    return fmt::format(
        "{} the region is too small for a {:.4g} m sphere (every sphere lies wholly inside it); make "
        "it larger than the largest sphere",
        head, diameter);
  long walls = 0;
  std::size_t worst = 0;
  for (std::size_t w = 0; w < by_wall.size(); ++w) {
    walls += by_wall[w];
    if (by_wall[w] > by_wall[worst]) worst = w;
  }
  if (tries > 0 && walls >= 0.9 * static_cast<double>(tries)) {
    std::string also;
    for (std::size_t w = 0; w < by_wall.size(); ++w)
      if (w != worst && by_wall[w] > 0)
        also += fmt::format("{}'{}'", also.empty() ? "; also " : ", ", sim.walls()[w].name);
    return fmt::format(
        "{} found no place for a {:.4g} m sphere: {:.0f}% of its {} tries touched a wall (wall '{}'{}), "
        "so walls exclude the region or most of it; move the region "
        "inside the container (a one-sided wall keeps particles on the side its normal points to)",
        head, diameter, 100.0 * static_cast<double>(walls) / static_cast<double>(tries), tries, sim.walls()[worst].name,
        also);
  }
  return fmt::format(
      "{} found no free place for a {:.4g} m sphere in {} tries ('attempts' = {} per sphere; one that "
      "finds no place in those gets up to 100 times as many): the region is full for random "
      "sequential addition, which "
      "jams near a volume fraction of 0.3 to 0.35 in a container; raise 'attempts', ask for fewer "
      "particles or a larger region, or fill in several stages that settle in between",
      head, diameter, tries, attempts);
}

}  // namespace

std::vector<PlannedParticle> plan_particles(const InsertSpec& spec, const MaterialTable& mat, Rng& rng) {
  std::vector<PlannedParticle> plan;
  const std::vector<double> share = volume_shares(spec, mat);
  const int nc = static_cast<int>(spec.components.size());
  if (spec.target == InsertSpec::Target::Count) {
    // Number of each component, rounded by largest remainder so they add up.
    std::vector<double> w(nc);
    for (int c = 0; c < nc; ++c) w[c] = share[c] / spec.components[c].size.mean_volume();
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    const auto n = static_cast<std::size_t>(std::llround(spec.amount));
    std::vector<std::size_t> count(nc);
    std::vector<std::pair<double, int>> rem;
    std::size_t assigned = 0;
    for (int c = 0; c < nc; ++c) {
      const double exact = w[c] / total * static_cast<double>(n);
      count[c] = static_cast<std::size_t>(std::floor(exact));
      assigned += count[c];
      rem.emplace_back(exact - std::floor(exact), c);
    }
    std::stable_sort(rem.begin(), rem.end(), [](auto& a, auto& b) { return a.first > b.first; });
    for (std::size_t k = 0; assigned < n; ++k, ++assigned) ++count[rem[k % nc].second];
    for (int c = 0; c < nc; ++c)
      for (std::size_t k = 0; k < count[c]; ++k) plan.push_back({c, spec.components[c].size.sample(rng)});
  } else {
    double total_volume = 0;
    if (spec.target == InsertSpec::Target::Mass) {
      double mean_rho = 0;
      for (int c = 0; c < nc; ++c) mean_rho += share[c] * mat.species(spec.components[c].species).density;
      total_volume = spec.amount / mean_rho;
    } else {
      total_volume = spec.amount * spec.region.volume();
    }
    for (int c = 0; c < nc; ++c) {
      double due = share[c] * total_volume;
      draw_volume(spec, c, due, rng, plan);
    }
  }
  sort_largest_first(plan);
  return plan;
}

std::vector<PlannedParticle> plan_by_mass(const InsertSpec& spec, const MaterialTable& mat,
                                          std::vector<double>& mass_due, Rng& rng) {
  std::vector<PlannedParticle> plan;
  for (int c = 0; c < static_cast<int>(spec.components.size()); ++c) {
    const double rho = mat.species(spec.components[c].species).density;
    double due = mass_due[c] / rho;
    draw_volume(spec, c, due, rng, plan);
    mass_due[c] = due * rho;
  }
  sort_largest_first(plan);
  return plan;
}

InsertResult place_particles(Simulation& sim, const InsertSpec& spec, std::vector<PlannedParticle> plan, Rng& rng,
                             bool all_or_error, std::vector<PlannedParticle>* left_over) {
  InsertResult res;
  res.requested = plan.size();
  if (plan.empty()) return res;
  const Particles& p = sim.particles();
  const std::size_t first_new = p.size();
  bool any_body = false;

  // Spatial hash over the region, holding nearby existing particles and new ones.
  Vec3 lo, hi;
  spec.region.bounds(lo, hi);
  // A shaped particle (a clump) is placed sphere by sphere: the hash holds
  // spheres, so its cells follow the largest sphere, not the bounding one.
  auto shape_of = [&](const PlannedParticle& q) -> const SpeciesShape& {
    return sim.species_shape(spec.components[q.component].species);
  };
  double rmax = 0;
  for (const auto& q : plan) {
    const SpeciesShape& sh = shape_of(q);
    double r = 0.5 * q.diameter;
    if (sh.kind == SpeciesShape::Kind::Clump) {
      r = 0;
      for (const SphereElement& e : sh.clump.spheres) r = std::max(r, e.radius * sh.scale_for(q.diameter));
    } else if (sh.kind == SpeciesShape::Kind::Superquadric) {
      r = sh.bounding_radius(q.diameter);
    }
    rmax = std::max(rmax, r);
  }
  const double reach = 2 * rmax + 1e-12;
  // The particles near the region, in blocks of the store on the threads
  // (a pour tests every particle at every batch: alone, the scan left the
  // second thread idle for 3 % of the pour benchmark), joined in order. The
  // neighbour list's blocks that no sphere of theirs can bring near the region
  // are skipped (NeighborList::block_may_reach: the heap below a pour's feed),
  // so the same particles are found, fewer tested.
  const NeighborList& nlist = sim.neighbors();
  const std::size_t boxed = nlist.boxed_rows();
  const std::size_t blocks = chunk_count(sim.threads(), p.size(), kThreadedScanFrom);
  std::vector<std::vector<std::size_t>> near_in(blocks);
  std::vector<double> rmax_in(blocks, rmax);
  for_chunks(sim.threads(), p.size(), blocks, [&](std::size_t b, std::size_t begin, std::size_t end) {
    const Vec3* x = p.x.data();
    const double* radius = p.radius.data();
    std::vector<std::size_t>& found = near_in[b];
    auto test = [&](std::size_t from, std::size_t to) {
      for (std::size_t i = from; i < to; ++i) {
        const double pad = reach + radius[i];
        // & rather than &&: no branch per coordinate (most particles are far)
        const bool in = (x[i].x > lo.x - pad) & (x[i].x < hi.x + pad) & (x[i].y > lo.y - pad) &
                        (x[i].y < hi.y + pad) & (x[i].z > lo.z - pad) & (x[i].z < hi.z + pad);
        if (in) found.push_back(i);
      }
    };
    std::size_t i = begin;
    while (i < std::min(end, boxed)) {
      const std::size_t box = i / NeighborList::kBoxBlock;
      const std::size_t stop = std::min({end, boxed, (box + 1) * NeighborList::kBoxBlock});
      if (nlist.block_may_reach(box, lo, hi, reach)) test(i, stop);
      i = stop;
    }
    test(i, end);
    for (std::size_t k : found) rmax_in[b] = std::max(rmax_in[b], radius[k]);
  });
  std::vector<std::size_t> nearby = std::move(near_in[0]);
  for (std::size_t b = 1; b < blocks; ++b) nearby.insert(nearby.end(), near_in[b].begin(), near_in[b].end());
  const double rmax_near = *std::max_element(rmax_in.begin(), rmax_in.end());
  const double cell = 2 * rmax_near;
  const Vec3 glo = lo - Vec3{cell, cell, cell} * 2;
  int dims[3];
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>((hi[d] - lo[d] + 4 * cell) / cell) + 1);
  const double ncells = double(dims[0]) * dims[1] * dims[2];
  if (ncells > 5e7)
    throw RunError(fmt::format("insertion '{}': region is {:.3g} cells of the largest diameter; too large to fill",
                               spec.name, ncells));
  struct Placed {
    Vec3 x;
    double r;
  };
  // A pour's batch of a few spheres among a few nearby ones: one list, each
  // try against all of it. The hash's cells (a vector per cell, made for
  // every batch) cost more than that (the pour benchmark's insertion, a batch
  // every step). Both find every overlap, so either gives the same places.
  const bool few = double(plan.size()) * double(nearby.size() + plan.size()) <= 4096.0;
  std::vector<Placed> listed;
  std::vector<std::vector<Placed>> cells(few ? 0 : static_cast<std::size_t>(ncells));
  auto cell_of = [&](const Vec3& x, int out[3]) {
    for (int d = 0; d < 3; ++d) out[d] = std::clamp(static_cast<int>((x[d] - glo[d]) / cell), 0, dims[d] - 1);
  };
  auto index = [&](int a, int b, int c) { return (std::size_t(c) * dims[1] + b) * dims[0] + a; };
  auto add = [&](const Vec3& x, double r) {
    if (few) {
      listed.push_back({x, r});
      return;
    }
    int c[3];
    cell_of(x, c);
    cells[index(c[0], c[1], c[2])].push_back({x, r});
  };
  for (std::size_t i : nearby) add(p.x[i], p.radius[i]);

  auto free_of_particles = [&](const Vec3& x, double r) {
    if (few) {
      for (const Placed& q : listed) {
        const double s = q.r + r;
        if (norm2(q.x - x) < s * s) return false;
      }
      return true;
    }
    int c[3];
    cell_of(x, c);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int a = c[0] + dx, b = c[1] + dy, e = c[2] + dz;
          if (a < 0 || b < 0 || e < 0 || a >= dims[0] || b >= dims[1] || e >= dims[2]) continue;
          for (const Placed& q : cells[index(a, b, e)]) {
            const double s = q.r + r;
            if (norm2(q.x - x) < s * s) return false;
          }
        }
    return true;
  };
  // The first active wall the sphere would touch, or -1.
  auto blocking_wall = [&](const Vec3& x, double r) {
    for (std::size_t k = 0; k < sim.walls().size(); ++k) {
      const Wall& w = sim.walls()[k];
      if (!w.active) continue;
      const Vec3 xl = w.to_local(x);
      if (w.mesh && w.mesh->near(xl, r)) return static_cast<int>(k);
      for (const Primitive& prim : w.primitives)
        if (touch(prim, xl, r)) return static_cast<int>(k);
    }
    return -1;
  };

  // A sphere that finds no place in `attempts` tries gets up to 100 times as
  // many (at most 10 million in all) before an insertion fails: near the
  // jamming limit of random sequential addition the free room is a few small
  // holes, which more tries still find. The first `attempts` tries are drawn
  // as they always were, so a fill that succeeds within them is unchanged.
  // Pours carry what does not fit over to their next batch instead.
  const long attempts = spec.attempts_per_particle;
  const long budget = all_or_error ? std::max(attempts, std::min(100 * attempts, 10'000'000L)) : attempts;
  std::vector<SphereElement> spheres;  // a clump's spheres, scaled, in the body frame
  std::vector<Vec3> at;                // and where a try puts them
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const PlannedParticle& q = plan[k];
    const SpeciesShape& shape = shape_of(q);
    // A body (a clump, a superquadric) is placed by its spheres: a clump's
    // own, a superquadric's bounding sphere (so superquadrics fill no denser
    // than their bounding spheres would; docs/scenario.md, 4.2).
    const bool clump = shape.is_body();
    // A sphere's centre is sampled for its radius; a body's centre of mass
    // for its bounding sphere, so the whole body lies in the region.
    const double r = clump ? shape.bounding_radius(q.diameter) : 0.5 * q.diameter;
    if (shape.kind == SpeciesShape::Kind::Clump) {
      spheres = scaled(shape.clump, shape.scale_for(q.diameter)).spheres;
      at.resize(spheres.size());
    } else if (clump) {
      spheres.assign(1, {{0, 0, 0}, r});
      at.resize(1);
    }
    bool ok = false, fits = true;
    Vec3 x;
    Quaternion orientation;
    long tries = 0, by_particles = 0;
    std::vector<long> by_wall(sim.walls().size(), 0);
    for (; tries < budget && !ok; ++tries) {
      if (!spec.region.sample_centre(r, rng, x)) {
        fits = false;
        break;
      }
      if (!clump) {
        if (!free_of_particles(x, r)) {
          ++by_particles;
          continue;
        }
        const int wall = blocking_wall(x, r);
        if (wall >= 0) ++by_wall[static_cast<std::size_t>(wall)];
        ok = wall < 0;
        continue;
      }
      // A clump: a uniformly random orientation, then every sphere checked.
      orientation = random_orientation(rng);
      bool free = true;
      for (std::size_t m = 0; m < spheres.size() && free; ++m) {
        at[m] = x + rotate(orientation, spheres[m].centre);
        free = free_of_particles(at[m], spheres[m].radius);
      }
      if (!free) {
        ++by_particles;
        continue;
      }
      int wall = -1;
      for (std::size_t m = 0; m < spheres.size() && wall < 0; ++m) wall = blocking_wall(at[m], spheres[m].radius);
      if (wall >= 0) ++by_wall[static_cast<std::size_t>(wall)];
      ok = wall < 0;
    }
    if (!ok) {
      if (all_or_error)
        throw RunError(
            insertion_failure(spec, sim, res.placed, plan.size(), q.diameter, fits, tries, attempts, by_wall));
      if (left_over) left_over->assign(plan.begin() + static_cast<std::ptrdiff_t>(k), plan.end());
      break;
    }
    const int sp = spec.components[q.component].species;
    if (clump) {
      any_body = true;
      sim.add_grain(sp, q.diameter, x, orientation, spec.velocity);
      res.mass += sim.bodies().mass.back();
      for (std::size_t m = 0; m < spheres.size(); ++m) add(at[m], spheres[m].radius);
    } else {
      sim.add_particle(sp, r, x, spec.velocity);
      res.mass += sim.particles().mass.back();
      add(x, r);
    }
    ++res.placed;
  }
  // Nothing placed, nothing changed: the lists stay. Spheres join them.
  if (res.placed > 0) {
    if (any_body)
      sim.particles_changed();
    else
      sim.particles_appended(first_new);
  }
  return res;
}

InsertResult insert(Simulation& sim, const InsertSpec& spec, Rng& rng) {
  return place_particles(sim, spec, plan_particles(spec, sim.materials(), rng), rng, true);
}

}  // namespace demix
