// The explicit multi-resolution MPS solver (sections 2-4.1 of the seed) with ghost-cell walls.
//
// One step (fractional step of section 2):
//   1. dt from the CFL (acoustic + advective) and viscous limits;
//   2. candidate lists (fluid-fluid and fluid-wall) built once at x^n, reused by every pass;
//   3. predictor: u* = u^n + dt (nu <lap u>_i + g), x* = x^n + dt u*           (Eq. 7, 18, 20, 35,
//   37)
//   4. n* at x* (Eq. 16 + 33), P from the EOS (Eq. 10), free surface P = 0 (Eq. 9);
//   5. corrector: u^{n+1} = u* - dt / rho <grad P>_i at x*, x^{n+1} = x^n + dt u^{n+1}
//                                                                            (Eq. 6, 17, 19, 34,
//                                                                            36)
//   6. the wall force of Eq. 41 accumulated per ghost cell during 3 and 5.
// With refinement zones (SolverParams::refinement_zones) a refinement stage comes first: particles
// split or merge at x^n (particle_refinement.hpp), then the lists of 2 are rebuilt.
// A coupling loop drives it as: set_body_state(...) -> step() -> body_node_forces(...).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mps/dimension.hpp"
#include "mps/domain.hpp"
#include "mps/ghost_cells.hpp"
#include "mps/hex_body.hpp"
#include "mps/kernel.hpp"
#include "mps/neighbor_list.hpp"
#include "mps/particle_refinement.hpp"
#include "mps/particles.hpp"

namespace fsi {
class State;
}

namespace mps {

using Vec3 = std::array<double, 3>;

struct SolverParams {
  /// 3, or 2 for a plane scene in the x-z plane (dimension.hpp): every particle and cell at
  /// y = 0, volumes, masses and Eq. 41 forces per metre of depth.
  Dimension dimension;
  double density = 1000.0;                      // rho (kg/m^3)
  double viscosity = 1.0e-6;                    // kinematic nu (m^2/s)
  double sound_speed = 20.0;                    // numerical c of Eq. 10 (m/s)
  double radius_factor = kDefaultRadiusFactor;  // k of Eq. 12
  double surface_beta = 0.97;                   // beta of Eq. 9
  double cfl = 0.2;                             // dt <= cfl l_min / (c + |v|max)
  double viscous_number = 0.125;                // dt <= viscous_number l_min^2 / nu
  double dt_max = std::numeric_limits<double>::infinity();
  Vec3 gravity{0.0, 0.0, -9.8};
  /// Gravity rises smoothly from 0 over this time (s), g (1 - cos(pi t / T)) / 2, so that a tank
  /// released from a regular lattice settles without an impact wave (0 = full gravity at once).
  double gravity_ramp_time = 0.0;
  /// Settling: for t < settle_time the particle velocities decay as dv/dt = -zeta(t) v with
  /// zeta(t) = settle_damping (1 + cos(pi t / T)) / 2, switched off smoothly at T. A tank filled
  /// with lattices of several spacings is not in equilibrium where they meet (n off n0 by ~1 %,
  /// i.e. c^2 rho / 100 of pressure); the column's acoustic modes that this excites are damped by
  /// the viscosity only at nu k^2 (~1/s), so without it they ring through the run. Not for scenes
  /// that start with a flow. 0 = off.
  double settle_time = 0.0;
  double settle_damping = 0.0;          // zeta_0 (1/s)
  double skin_fraction = 0.15;          // candidate-list skin in units of l_min
  double r_floor_fraction = 0.05;       // kernel distance floor in units of l_i (singular kernel)
  bool clamp_negative_pressure = true;  // P = max(P, 0) after Eq. 10
  /// Artificial viscosity alpha: fluid-fluid pairs use nu + alpha c l_i in Eq. 7 (0 = off).
  double artificial_viscosity = 0.0;
  /// Pressure-gradient form: false = Eq. 6 as printed (P_i + P_j, antisymmetric pair force);
  /// true = Koshizuka's (P_j - P_min,i) with P_min,i the smallest pressure within r_e,i.
  bool gradient_min_shift = false;
  /// "corrected": Eq. 6's sum form made first-order consistent with the corrective matrix
  /// C = M^-1, M_i = (d / n0) sum_j w_ij r_ij r_ij^T / r_ij^2 over the same neighbours and wall
  /// points (Randles & Libersky 1996; Khayyer & Gotoh 2011 for MPS). A fluid pair contributes
  /// (P_i C_j + P_j C_i) r_ij w_ij / r_ij^2: symmetric in i and j, so every pair force keeps its
  /// equal and opposite reaction, and with P_i = 0 it sums to C_i M_i grad P, exact for a linear
  /// field on any arrangement (Eq. 6 is exact only on the cubic lattice). Wall points use
  /// (P_i + P_c) C_i, the reaction on the cell the same vector (Eq. 41). C = I for surface
  /// particles and where det M < 0.5.
  bool gradient_correction = false;
  /// With gradient_correction: a particle that sees particles of a finer level (within r_e,i)
  /// and is not on the free surface takes the difference form
  /// C_i (d / n0) sum_j (P_j - P_i) r_ij w_ij / r_ij^2 instead of (P_i C_j + P_j C_i). Why: the
  /// symmetric form carries P_i times the arrangement's zero-order error sum_j C_j r w / r^2, and
  /// a coarse particle sees the fine ones through Eq. 13, its singular kernel sampled at the fine
  /// particles' own distances, so that this error is not zero even on ideal lattices (beside a
  /// 2:1 fine lattice (d / n0) sum r w / r^2 = 0.048 / l_c in 2D at k = 2.9): P_i times it pushes
  /// the coarse layer away, and the column settles with the fine side 3-7 % of rho g H below the
  /// coarse (fluid_mps/README.md, "The level interface"). The difference form is exact for a
  /// linear field on any arrangement. Only the coarser side: a fine particle sees the coarse one
  /// through the virtual split (Eq. 14-15), the fine lattice continued, and keeps the symmetric
  /// form's repulsion (with the difference form on both sides an interface that meets a wall
  /// came apart). Along the axes in which a wall within r_e,i has a normal component
  /// (wall_normal_terms' axes) the symmetric P_i term stays: it balances the wall's own, the
  /// wall's repulsion. Free-surface particles (C = I) keep the symmetric form.
  bool cross_level_difference = false;
  /// Wall pressure P_c seen by particle i (tests/fluid_mps/test_fluid_hydrostatic.cc decides):
  ///  Particle:    P_c = P_i (Eq. 35 as printed; sub-cells + rho g.(x_cvir - x_c), Eq. 36);
  ///  Hydrostatic: P_c = P_i + rho g.(x_c - x_i), isotropic extrapolation;
  ///  Mirror:      P_c = P_i + rho (g.n)(n.(x_c - x_i)) with n the cell's wetted-surface normal,
  ///               the Neumann condition dP/dn = rho g.n of a mirror particle (no vertical load
  ///               on vertical walls); cells without a normal fall back to Hydrostatic.
  enum class WallPressure { Particle, Hydrostatic, Mirror };
  WallPressure wall_pressure = WallPressure::Hydrostatic;
  /// Moving walls: the Hydrostatic / Mirror extrapolation uses g - a_c (a_c the cell's
  /// acceleration), the pressure field of fluid that accelerates with the wall (Adami et al.
  /// 2012's generalised wall condition; Eq. 35 is silent). false: g alone, as for a static wall.
  bool wall_acceleration = true;
  /// The wall terms of the pressure gradient (Eq. 34, 36, their Eq. 41 reactions) and of the
  /// continuity density's divergence only along the axes in which the cell's wetted-surface
  /// normal has a component. Why: a discrete wall of cells pushes a particle tangentially as
  /// well, by an amount that depends on where the particle sits between the cells' centres (a
  /// 2 mm shift of a 20 mm lattice along a side wall takes 5 % of the hydrostatic support from
  /// the wall's layer, 7 % in a corner: fluid_mps/README.md), and that tangential force grows as
  /// the column compresses and slides along the wall: a wall-driven instability. A static wall
  /// presses only normally (the viscous term carries its friction).
  bool wall_normal_terms = false;
  /// Wall collision (wall_collision.cc): a particle nearer a wall integration point than
  /// collision_distance (l_i + l_c) / 2 and approaching it loses (1 + restitution) of its
  /// approach velocity (0 = off).
  double collision_distance = 0.0;
  double restitution = 0.2;
  /// Collide with the static walls' points only, not with the bodies' (add_hex_body): the
  /// tank keeps its splash in while a moving body meets the water through pressure alone.
  bool collision_static_only = false;
  /// Collide free-surface particles only (Eq. 9: P = 0, no pressure push from a wall): the
  /// splash; particles inside the water keep the wall terms of Eq. 34-36 alone.
  bool collision_surface_only = false;
  // ---- the enhanced scheme (fluid.scheme = "enhanced", scheme.cc): each a choice of its own ----
  /// How the pressure's density is found. Summation: Eq. 16 + 33, P = c^2 rho (n*/n0 - 1) (Eq. 10,
  /// the seed). Continuity: each particle carries a density evolved by D rho_i / Dt =
  /// -rho_i <div u>_i + diffusion (density_pass.cc), P = c^2 (rho_i - rho_0); the particle
  /// arrangement no longer sets the pressure, so a disordered lattice is not a noisy pressure
  /// (Jandaghian & Shakibaeinia 2020's enhanced WC-MPS; every delta-SPH code). n* still finds
  /// the free surface (Eq. 9).
  enum class DensityModel { Summation, Continuity };
  DensityModel density_model = DensityModel::Summation;
  /// Density diffusion of the continuity equation, delta c l_i <lap (rho - rho_H)>_i with the MPS
  /// Laplacian of Eq. 7 (density_pass.cc). Molteni: rho_H = 0 (Molteni & Colagrossi 2009: does
  /// not vanish on a hydrostatic field, so a tank at rest creeps); Fourtakas: the hydrostatic
  /// difference rho_0 g.(x_j - x_i) / c^2 of each pair removed (Fourtakas et al. 2019), so a
  /// tank at rest feels none; Antuono: the pair's linear part (<grad rho>_i + <grad rho>_j) / 2
  /// . r_ij removed with the renormalised gradient (Antuono et al. 2010; density_gradient.cc),
  /// zero for every linear field.
  enum class DensityDiffusion { None, Molteni, Fourtakas, Antuono };
  DensityDiffusion density_diffusion = DensityDiffusion::None;
  double diffusion_delta = 0.1;  // delta (dimensionless; delta-SPH's 0.1)
  /// Particle shifting after the corrector (particle_shifting.cc): dr_i = -A l_i (|u_i| +
  /// shifting_floor c) dt s_i (Lind et al. 2012 in the velocity-scaled form of Skillen et al.
  /// 2013), only tangential on the free surface (Eq. 9 particles), capped at shifting_max l_i.
  /// Lind: s_i = <grad C>_i, the concentration gradient with a smooth weight; Consistency: s_i =
  /// the zero-order error of Eq. 6, (d / n0) sum r_ij w_ij / r_ij^2 over the gradient's own
  /// neighbours and wall points, the vector that multiplies P_i in the pressure gradient.
  enum class Shifting { None, Lind, Consistency };
  Shifting shifting = Shifting::None;
  double shifting_coefficient = 2.0;  // A
  double shifting_max = 0.1;          // |dr| <= shifting_max l_i per step
  double shifting_floor = 0.0;        // U_s / c: still water is shifted at this speed too
  bool adaptive_split = true;         // m^3 virtual split, m = ceil(l_j/l_i - 0.2); false: seed's 8
  double split_offset_scale = 1.0;    // 1: sub-cube centres (+/- l/4 for 8); 0.5: the seed's l/8
  int reorder_interval = 10;          // steps between sorting particles by cell (locality)
  /// Adaptive particle refinement ([[fluid.refinement_zone]], particle_refinement.hpp): each
  /// zone's spacing becomes a level (so the time step's l_min is the finest zone's from the
  /// start), and every step begins with the refinement stage. Empty: the seed's fixed levels,
  /// and no stage at all.
  std::vector<RefinementZone> refinement_zones;
  /// Steps between refinement stages (1: every step). A stage that splits or merges rebuilds
  /// both candidate lists; staged every few steps, a flow that splits at every step keeps the
  /// lists' reuse, and a particle splits at most this many steps late (at CFL 0.2 and |v| <=
  /// c / 10, at most 0.02 l_min of travel per step). On steps_ (checkpointed): a restart stages
  /// at the same steps.
  int refinement_interval = 1;
  Vec3 domain_lo{-1e30, -1e30, -1e30}, domain_hi{1e30, 1e30, 1e30};  // leaving it is an error
};

class Solver {
 public:
  Solver(const SolverParams& params, Particles particles, std::vector<WallInfo> walls,
         GhostCells static_cells);

  // ---- moving wall bodies (the coupling API) ----
  /// Adds a moving wall from interface hexahedra; returns the body index. The body's wall id is
  /// body_wall(body).
  int add_hex_body(const std::string& name, bool no_slip, std::vector<double> nodes,
                   std::vector<std::uint32_t> hexes, std::vector<double> normals = {});
  /// Node positions and velocities (N x 3 each) of a body before the next step, and optionally
  /// the nodes' accelerations (N x 3; empty: zero), which enter the wall pressure
  /// (SolverParams::wall_acceleration).
  void set_body_state(int body, const std::vector<double>& x, const std::vector<double>& v,
                      const std::vector<double>& a = {});
  /// The fluid force on each node (N x 3, N) from the last step (Eq. 41, 1/8 per node).
  const std::vector<double>& body_node_forces(int body) const;
  Vec3 body_force(int body) const { return wall_force(body_wall(body)); }
  int body_wall(int body) const { return bodies_.at(body).wall; }
  const HexBody& body(int b) const { return *bodies_.at(b).hex; }
  std::size_t bodies() const { return bodies_.size(); }

  // ---- stepping ----
  /// Advances one step of min(stable_dt(), dt_limit); returns dt. The limit lets a coupled run end
  /// its last window exactly at end_time. Throws fsi::RunError on a NaN or a particle leaving the
  /// domain, std::invalid_argument for a limit that is not > 0.
  double step(double dt_limit = std::numeric_limits<double>::infinity());
  /// The time step the next step() will take.
  double stable_dt() const;
  /// Number density (fluid + wall) at the current positions, without moving anything (tests);
  /// dt > 0 also advances the continuity density by dt at the current velocities.
  void compute_number_density(double dt = 0.0);

  // ---- results ----
  const Particles& particles() const { return p_; }
  Particles& particles() { return p_; }
  const GhostCells& cells() const { return cells_; }
  const std::vector<WallInfo>& walls() const { return walls_; }
  /// Fluid force on every ghost cell from the last step (3 per cell).
  const std::vector<double>& cell_forces() const { return cell_force_; }
  /// Fluid force on wall w (sum over its cells) from the last step.
  Vec3 wall_force(int w) const;
  /// Wall part of the number density of each particle (Eq. 33) from the last evaluation.
  const std::vector<double>& wall_number_density() const { return n_wall_; }
  const std::vector<double>& spacings() const { return spacing_; }
  double n0(int level) const { return n0_.at(level); }
  double lambda0(int level) const { return lambda0_.at(level); }
  double time() const { return t_; }
  std::int64_t steps() const { return steps_; }
  double last_dt() const { return dt_; }
  double kinetic_energy() const;
  /// Gravity at the current time (after the ramp).
  Vec3 gravity_now() const;
  double total_mass() const;
  /// Pair evaluations (fluid-fluid + fluid-wall list entries visited, all passes) so far.
  std::int64_t pair_evaluations() const { return pair_evals_; }
  /// How often the fluid-fluid candidate list was built (kept while exact, see ensure_lists).
  std::int64_t list_builds() const { return list_builds_; }
  /// How often the fluid-wall list was built (kept longer than the fluid list: ensure_lists).
  std::int64_t wall_list_builds() const { return wall_list_builds_; }
  /// Largest particle shift of one step so far (SolverParams::shifting; m).
  double max_shift() const { return max_shift_; }
  /// Wall collisions (wall_collision.cc) so far: particle-point corrections applied.
  std::size_t wall_collisions() const { return collisions_; }
  /// Splits and merges of the refinement stage so far (all zero without zones).
  const RefinementCounts& refinement_counts() const { return refined_; }
  /// Fine particles that could merge (beyond every zone's band, finer than their home) but found
  /// no compact group at the last stage: the children a flow has mixed.
  std::size_t refinement_waiting() const;
  /// Whether the run has refinement zones (a refinement stage in every step).
  bool refining() const { return refinement_ != nullptr; }
  /// The refinement stage alone (normally the start of step()): splits and merges at the
  /// current positions, then marks the lists for a rebuild if the particles changed.
  RefinementCounts refinement_stage();
  /// Seconds spent in the pair passes and in list building so far.
  double pass_seconds() const { return pass_s_; }
  double list_seconds() const { return list_s_; }
  const SolverParams& params() const { return prm_; }
  const NeighborList& fluid_list() const { return ff_; }
  const NeighborList& wall_list() const { return fw_; }
  /// Number of wall integration points over all levels' views (cells, or sub-cells where split).
  std::size_t wall_points() const { return wpts_.size(); }
  /// The wall integration points themselves (fw_ indexes them), static ones first.
  const GhostCells& wall_view_points() const { return wpts_; }
  /// The resolution level whose particles see wall point `pt` (tests: brute-force lists).
  int wall_point_level(std::size_t pt) const;
  /// How many wall points belong to static cells (split and gridded once).
  std::size_t static_wall_points() const { return static_pts_; }
  /// Rebuilds whichever candidate list may have lost a pair since it was built, at the current
  /// positions (normally done inside step(); tests move particles and bodies by hand).
  void update_lists() { ensure_lists(false); }
  /// Builds the candidate lists at the current positions (normally done inside step()).
  void build_lists();
  /// One number-density pass (Eq. 16 + 33, then Eq. 9-10) over the current lists, for
  /// benchmarks; returns the pair entries visited.
  std::size_t number_density_pass();
  /// One pressure-gradient pass (Eq. 22 + 39) into g (3 arrays of n) at the particles' current
  /// pressures, with its Eq. 41 cell forces (benchmarks, tests); returns the pair entries visited.
  /// The corrected form uses the C_i of the last density pass (compute_number_density()).
  std::size_t pressure_gradient_pass(std::vector<double>& gx, std::vector<double>& gy,
                                     std::vector<double>& gz);

  // ---- several processes (domain.hpp, mpi_domain.hpp) ----
  /// Runs this solver as one rank's part of a decomposition (null: alone). Rows [0,
  /// owned_rows()) are then this rank's, the rest halo copies; step() calls the domain's
  /// collectives (every rank steps together), reorders nothing (the domain orders the rows when
  /// it migrates) and sums the Eq. 41 forces of owned rows over the ranks.
  void set_domain(Domain* d) { domain_ = d; }
  Domain* domain() const { return domain_; }
  std::size_t owned_rows() const { return domain_ ? domain_->owned() : p_.size(); }
  /// The per-particle arrays a halo refresh at `stage` copies (domain.hpp).
  std::vector<HaloField> halo_fields(HaloStage stage);
  /// After a domain replaced the particle rows: the per-particle scratch follows the count and
  /// both candidate lists are rebuilt at the next ensure_lists.
  void particles_replaced();

  // ---- checkpoint and restart (checkpoint.cc) ----
  /// Everything the next step reads, under "fluid/": the particles in their current order, time,
  /// step, the candidate lists with the positions they were built at and the reordering clock
  /// (list reuse makes step n depend on when the lists were built: GUIDE section 7), the
  /// bodies' states and the moving wall points, the counters summary.json reports.
  void save_state(fsi::State& st) const;
  /// Restores save_state()'s state into a solver built from the same case with the same bodies
  /// added; the next step() is then bit for bit the step the saved run took.
  void load_state(const fsi::State& st);

 private:
  struct Body {
    std::unique_ptr<HexBody> hex;
    int wall = 0;
    std::size_t first = 0;  // first cell in cells_
    std::vector<double> node_force;
  };
  void viscosity_pass(std::vector<double>& ax, std::vector<double>& ay, std::vector<double>& az);
  /// dt > 0 advances the continuity density by dt (step()); 0 only evaluates (tests, benchmarks).
  void density_pass(double dt = 0.0);
  /// kCorrect: also C_i (SolverParams::gradient_correction); kField: also <div u>_i, the
  /// density diffusion and <grad C>_i (continuity density, shifting).
  template <bool kCorrect, bool kField>
  void density_pass_impl(double dt);
  /// <grad rho>_i renormalised, into rho_grad_ (density_gradient.cc; the Antuono diffusion).
  void density_gradient_pass();
  /// Shifts the particles by the <grad C>_i of the last density pass (particle_shifting.cc);
  /// gx.. is <grad P>_i, for the continuity density's Taylor correction.
  void shifting_pass(double dt, const std::vector<double>& gx, const std::vector<double>& gy,
                     const std::vector<double>& gz);
  void pressure_pass(std::vector<double>& gx, std::vector<double>& gy, std::vector<double>& gz);
  void reduce_cell_forces();
  /// SolverParams::wall_normal_terms: the axes particle i's wall is not invariant in (bits).
  unsigned wall_axes_of(std::size_t i, double rei2) const;
  std::size_t wall_collision_pass(double dt);
  void settle(double dt);                           // SolverParams::settle_time
  std::unique_ptr<ParticleRefinement> refinement_;  // null without zones
  /// The refinement stage of one rank of several (refinement_on_ranks.cc).
  RefinementCounts refinement_stage_on_ranks();
  RefinementCounts refined_;  // summed over the run
  std::int64_t next_id_ = 0;  // id of the next particle a split makes
  void check_state() const;
  /// Sorts the particles by bucket cell; returns the permutation (new k = old perm[k]).
  std::vector<std::int32_t> reorder();

  SolverParams prm_;
  Particles p_;
  std::vector<WallInfo> walls_;
  GhostCells cells_;
  std::vector<Body> bodies_;
  std::vector<double> spacing_, n0_, lambda0_;  // per level
  std::vector<double> vol_ratio_;  // V_j / V_i = (l_j / l_i)^d per level pair (Eq. 13, 15)
  std::vector<int> split_m_;       // virtual split order per level pair
  std::vector<std::vector<std::array<double, 3>>> split_off_;  // absolute offsets per pair
  double l_min_ = 0.0, skin_ = 0.0;
  NeighborList ff_, fw_;  // fw_ indexes wpts_
  // Wall views: per level, the ghost cells as integration points (split where l_c > l_i).
  // wpts_ holds first the static cells' points of every level (split and gridded once), then
  // the moving bodies' points of every level (re-split and re-gridded on every list build).
  GhostCells wpts_;
  std::vector<std::int32_t> wparent_;          // cell of each point
  std::vector<double> wfx_, wfy_, wfz_, wvf_;  // per moving point: offset / l_c, volume / V_c
  std::size_t static_cells_ = 0;  // cells_[0, static_cells_) are static; the bodies' follow
  std::size_t static_pts_ = 0;    // wpts_[0, static_pts_) are the static cells' points
  std::vector<std::size_t> static_begin_, moving_begin_;  // per level (size levels + 1)
  std::vector<LevelGrids> static_grids_, moving_grids_;   // per level, over those ranges
  bool static_views_valid_ = false;
  LevelGrids fluid_grids_;                                   // kept to reuse its storage
  std::vector<std::vector<CandidateTargets>> wall_targets_;  // per level: static, moving
  std::size_t first_moving_cell() const;
  void add_view_points(std::size_t level, std::size_t c0, std::size_t c1, bool moving);
  void build_static_views();
  void build_moving_views();
  void build_wall_candidates();
  bool cells_dirty_ = true;
  std::vector<double> n_wall_;
  std::vector<double> rho_next_;  // continuity density after this step (density_pass_impl)
  std::vector<double> grad_c_;    // 3 per particle: <grad C>_i of the last density pass
  std::vector<double> rho_grad_;  // 3 per particle: <grad rho>_i (density_gradient_pass)
  double max_shift_ = 0.0;        // largest shift of any particle so far (m)
  std::vector<double> shift_;     // 3 per particle: this step's shift (shifting_pass)
  double shift_norm_ = 1.0;       // m0 of <grad C> (pass_kernels.hpp shift_weight)
  std::vector<double> corr_;  // 6 per particle: C_i (xx, yy, zz, xy, xz, yz), gradient_correction
  std::vector<double> cell_force_;  // 3 per cell
  std::vector<double> cell_acc_;    // 3 per cell: wall acceleration (0: static, or the option off)
  std::size_t collisions_ = 0;      // wall collisions so far (wall_collision_pass)
  std::vector<std::vector<double>> thread_force_;  // per-thread accumulation buffers
  std::vector<double> bx_, by_, bz_;               // positions at the fluid list's build
  std::vector<double> bwx_, bwy_, bwz_;            // positions at the wall list's build
  std::vector<double> cbx_, cby_, cbz_, cbl_;      // moving cells' positions, sizes at list build
  bool lists_valid_ = false;
  std::int64_t last_reorder_ = 0, list_builds_ = 0, wall_list_builds_ = 0;
  NeighborList fw_permuted_;               // scratch of permute_wall_list
  std::vector<double> fw_permuted_shift_;  // scratch of permute_wall_list
  /// Largest particle displacement since the positions (bx, by, bz), and largest moving
  /// wall-point displacement since the wall list was built.
  double max_particle_shift(const std::vector<double>& bx, const std::vector<double>& by,
                            const std::vector<double>& bz) const;
  double max_cell_shift() const;
  void build_fluid_list();
  void build_wall_list();
  void permute_wall_list(const std::vector<std::int32_t>& perm);
  void refresh_moving_points();
  /// Rebuilds the lists unless every pair within k max(l_i, l_j) is still in them.
  void ensure_lists(bool allow_reorder);
  double t_ = 0.0, dt_ = 0.0;
  std::int64_t steps_ = 0, pair_evals_ = 0;
  Domain* domain_ = nullptr;  // set_domain: one rank of several (null: alone)
  void reset_force_buffers();
  double pass_s_ = 0.0, list_s_ = 0.0;
};

}  // namespace mps
