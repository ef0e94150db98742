// Adaptive particle refinement (issue 22): refinement zones in which coarse particles split into
// finer children, and beyond which fine particles merge back into coarse ones.
//
// The seed's multi-resolution (Eq. 11-25) fixes each particle's spacing l_i for the whole run;
// the levels mix as the flow mixes them (the seed's Fig. 8). Here a particle's spacing follows
// the zones it is in, in the manner of Feldman & Bonet (2007) and Vacondio et al. (2013): the
// pairs that cross levels are still the seed's virtual points (Eq. 13-15), only who is fine
// changes.
//
//  - Split. A particle of spacing L inside a zone of spacing s < L (L = m s, m an integer)
//    becomes m^d children of spacing s (2D: m x m in the x-z plane, 3D: m x m x m) at the
//    centres of the m^d sub-cells of its own cell: x_j + ((a + 1/2) / m - 1/2) L per axis, i.e.
//    +/- L/4 for 2:1. These are the points of Eq. 14-15's virtual split (kernel.hpp,
//    VirtualSplit, offset scale 1), the sub-cube centres that the GUIDE's section 2 found to
//    make a fine particle inside a coarse lattice see exactly the fine lattice: children of a
//    lattice of parents form the fine lattice itself, whose number density is n0 of the fine
//    level (Eq. 5), so the split leaves no pressure step (P = c^2 rho (n*/n0 - 1), Eq. 10) where
//    the lattice was regular. Each child has the volume (and mass rho V, Eq. 13's V_j) L^d / m^d
//    and the parent's velocity: mass, momentum and volume are conserved. Its pressure is the
//    parent's with the hydrostatic correction of the virtual points, P_c = P_j + rho g.(x_c -
//    x_j) (Eq. 19-20 in the gravity-vector form, GUIDE section 2), and a continuity density
//    (fluid.density_model = "continuity") likewise rho_c = rho_j + rho_0 g.(x_c - x_j) / c^2, so
//    that the children's mean is the parent's value.
//  - Merge. Fine particles beyond every zone that wants them fine (its box grown by the zone's
//    hysteresis band) merge back towards their home level (the spacing of the region they came
//    from) when m^d of them, of the same level and home, form a compact group: all within the
//    box of side L about their centroid, as the children of one parent would be. The group is
//    sought first in the cells of side L with the particle in a corner (the cells of the parents
//    on a lattice of children, found from the lattice's lowest corner up), then among the
//    particle's nearest candidates in any direction (where the flow has mixed them). The merged
//    particle sits at the mass-weighted centroid with the mass-weighted velocity (momentum
//    conserved), the group's mean pressure and continuity density (the value at the centroid
//    for a linear, e.g. hydrostatic, field: no pressure jump), the group's smallest id. A fine
//    particle that finds no such group stays fine; nothing else creates or removes a particle.
//  - Hysteresis. A particle splits inside the zone's box and merges only beyond the box grown by
//    `band`: one that oscillates across the box's face by less than the band is split once and
//    then stays fine.
//  - Body zones. The zone is the water within `distance` of a moving body's ghost cells (the
//    distance to a cell's centre less half its size), re-evaluated at every stage where the body
//    is then; its band grows the distance.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mps/dimension.hpp"
#include "mps/particles.hpp"

namespace mps {

/// A region in which particles are kept at `spacing` or finer ([[fluid.refinement_zone]]): a
/// box, or (body not empty) the water within `distance` of a moving wall body's cells, so that
/// the water about to hit a plate or a cylinder is fine wherever it came from.
struct RefinementZone {
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};  // corners (m); 2D: y ignored
  double spacing = 0.0;                            // the spacing wanted inside (m)
  double band = 0.0;      // hysteresis (m): fine particles merge only beyond the zone grown by it
  std::string body;       // a moving wall's name (Solver::add_hex_body); empty: the box
  double distance = 0.0;  // body zones: from the body's cells (centre less half the cell size)
  /// A box zone.
  static RefinementZone box(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                            double spacing, double band) {
    RefinementZone z;
    z.lo = lo, z.hi = hi, z.spacing = spacing, z.band = band;
    return z;
  }
};

/// What refinement stages did (per call, or summed over a run).
struct RefinementCounts {
  std::int64_t splits = 0;    // parents split
  std::int64_t children = 0;  // particles those splits made (the parents included)
  std::int64_t merges = 0;    // groups merged
  std::int64_t merged = 0;    // fine particles those merges took
  RefinementCounts& operator+=(const RefinementCounts& o) {
    splits += o.splits, children += o.children, merges += o.merges, merged += o.merged;
    return *this;
  }
  /// Particles added minus particles removed.
  std::int64_t net() const { return (children - splits) - (merged - merges); }
};

class ParticleRefinement {
 public:
  /// `spacings`: the solver's levels, finest first (they must include every zone's spacing);
  /// rho0 and c: the reference density and the numerical sound speed (Eq. 10), for the
  /// hydrostatic correction of a child's continuity density. Throws std::invalid_argument when
  /// a zone's spacing is not a level or a coarser level is not an integer multiple of it.
  ParticleRefinement(std::vector<RefinementZone> zones, std::vector<double> spacings, Dimension dim,
                     double rho0, double sound_speed, bool continuity);

  /// Where the body of zone k is now: its cells' centres and sizes (n of each). Called before
  /// each apply() for every body zone (Solver::refinement_stage); until then the zone is empty.
  void set_body_cells(std::size_t k, const double* x, const double* y, const double* z,
                      const double* l, std::size_t n);
  /// Whether zone k, grown by `grow`, contains x.
  bool contains(std::size_t k, double x, double y, double z, double grow) const;

  /// The finest level that a zone containing x asks for, or `level` if none asks for finer.
  int split_level(double x, double y, double z, int level) const;
  /// The level a particle of `level` at x may merge into: the coarsest level no coarser than
  /// `home` that every zone whose grown box (band) contains x allows; `level` when none.
  int merge_level(double x, double y, double z, int level, int home) const;

  /// Splits particle i into m^d children of `child_level` (m = l_i / l_child): i becomes the
  /// first child (keeping its id), the others are appended with ids next_id, next_id + 1, ...
  /// g: gravity now, for the children's pressures (Eq. 19-20).
  void split(Particles& p, std::size_t i, int child_level, const std::array<double, 3>& g,
             std::int64_t& next_id) const;
  /// Merges the particles `group` (m^d of one level) into one of `level`, written into the
  /// group's first entry; the others are marked in `removed` (the caller compacts).
  void merge(Particles& p, const std::vector<std::int32_t>& group, int level,
             std::vector<std::uint8_t>& removed) const;

  /// One refinement stage over all particles: the splits, then the merges, then the removed
  /// particles compacted away (the others keep their order). Returns what it did.
  /// `splits` / `merges` false leave that part out (several ranks: each splits its own
  /// particles, the merges of every rank's candidates are made on one, so that a family split by
  /// a slab's cut still merges).
  /// `split_rows`: only rows [0, split_rows) may split (several ranks: the owned ones).
  RefinementCounts apply(Particles& p, const std::array<double, 3>& g, std::int64_t& next_id,
                         bool splits = true, bool merges = true,
                         std::size_t split_rows = static_cast<std::size_t>(-1)) const;
  /// Whether particle i may merge now (finer than its home, beyond every band that wants it so).
  bool merge_candidate(const Particles& p, std::size_t i) const {
    return p.home[i] > p.level[i] &&
           merge_level(p.x[i], p.y[i], p.z[i], p.level[i], p.home[i]) != p.level[i];
  }
  /// Whether apply() could change any of rows [0, rows): a particle to split, or one that could
  /// merge (several ranks: a stage with nothing to do on any rank leaves the halo as it is).
  bool has_work(const Particles& p, std::size_t rows) const;

  /// m of a split or merge between a finer level f and a coarser level c (l_c = m l_f).
  int ratio(int fine, int coarse) const { return ratio_[fine * nl_ + coarse]; }
  const std::vector<RefinementZone>& zones() const { return zones_; }

 private:
  /// Fills `out` with the m^d - 1 particles that complete particle i's group, if a compact one
  /// exists among the candidates `cand` of the same class; false otherwise.
  bool find_group(const Particles& p, std::size_t i, int target, const std::vector<int>& target_of,
                  const std::vector<std::uint8_t>& taken, std::vector<std::int32_t>& out) const;

  // A body zone's cells, bucketed (sorted cell keys) with buckets of the zone's reach.
  struct BodyCells {
    std::vector<double> x, y, z, half;
    std::vector<std::int64_t> key;  // sorted
    std::vector<std::int32_t> idx;  // cell of each key
    double h = 1.0;
    std::array<double, 3> lo{0, 0, 0};
    std::array<std::int64_t, 3> n{1, 1, 1};
    // The cells' bounding box (each cell grown by its half size): a point farther than the
    // reach from it is outside the zone without visiting a cell.
    std::array<double, 3> box_lo{0, 0, 0}, box_hi{0, 0, 0};
  };
  std::vector<BodyCells> body_cells_;  // per zone (empty for boxes)
  std::vector<RefinementZone> zones_;
  std::vector<int> zone_level_;  // level of each zone's spacing
  std::vector<double> spacing_;  // per level, finest first
  std::size_t nl_ = 0;
  std::vector<int> ratio_;  // l_c / l_f per level pair (0 where not an integer >= 2)
  Dimension dim_;
  double rho0_ = 1000.0, c_ = 1.0;
  bool continuity_ = false;
  // Candidates of the merge stage bucketed by cell (built by apply, read by find_group).
  mutable std::vector<std::int64_t> bucket_key_;  // cell key of each entry, sorted
  mutable std::vector<std::int32_t> bucket_idx_;
  mutable double bucket_h_ = 1.0;
  mutable std::array<double, 3> bucket_lo_{0, 0, 0};
  mutable std::array<std::int64_t, 3> bucket_n_{1, 1, 1};
};

}  // namespace mps
