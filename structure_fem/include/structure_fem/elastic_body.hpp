// The elastic body: the narrow, deal.II-free interface of the FE structure solver that the
// executable drives and that the coupling connects to ZeroMQ (docs/CONVENTIONS.md "Interface
// layout"). Per step the fluid gets the interface nodes' positions and velocities and gives
// back one force per interface node, applied as a nodal load (the reaction of Eq. 41).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/state.hpp"
#include "structure_fem/static_solver.hpp"
#include "structure_fem/structure_config.hpp"

namespace fsi::fem {

/// Energy account of a run: kinetic + strain - external_work + damping_work is conserved.
struct Energies {
  double kinetic = 0, strain = 0, external_work = 0, damping_work = 0;
  double balance() const { return kinetic + strain - external_work + damping_work; }
};

class ElasticBody {
 public:
  /// Reads [structure] and the shared keys it needs, builds the mesh, checks every value that
  /// depends on it (face ids, watch points), and settles the initial state: at rest, or bent
  /// statically under [structure.preload] which is then released. Throws InputError.
  explicit ElasticBody(const CaseFile& case_file);
  explicit ElasticBody(const StructureConfig& config);
  ~ElasticBody();
  ElasticBody(ElasticBody&&) noexcept;

  const StructureConfig& config() const;
  std::size_t n_nodes() const;
  std::size_t n_cells() const;
  double mass() const;
  double volume() const;

  // ---- interface description (constant over a run) ----
  std::size_t n_interface_nodes() const;
  std::size_t n_interface_cells() const;
  /// 8 interface-node indices per interface cell, VTK hexahedron order (2D: 4, VTK_QUAD order,
  /// counter-clockwise in the x-z plane seen from -y).
  const std::vector<std::uint32_t>& interface_cells() const;
  /// The FE node of each interface node.
  const std::vector<std::uint32_t>& interface_fe_nodes() const;

  // ---- per step ----
  /// Current positions x = X + u of the interface nodes: 3 doubles per node, m.
  void interface_positions(double* xyz) const;
  /// Current velocities of the interface nodes: 3 doubles per node, m/s.
  void interface_velocities(double* v) const;
  /// External (fluid) force on each interface node, 3 doubles per node, N; held until replaced.
  void set_interface_forces(const double* f);

  /// The step the explicit integrator takes: safety * critical step of the lumped system at
  /// the current state (re-estimated every 500 steps: St. Venant-Kirchhoff stiffens in tension).
  double stable_time_step() const;
  /// Advances by dt, in ceil(dt / stable_time_step() - 0.01) equal substeps (a dt up to 1% over
  /// the stable step is taken in one, within the safety factor's margin) with the external forces
  /// held constant. Returns the number of substeps. Throws RunError on a non-finite state.
  int advance(double dt);
  double time() const;
  long steps() const;

  /// Static equilibrium under gravity, dead loads and interface forces (Newton, load steps from
  /// structure.load_steps); leaves the body at rest there. With structure.analysis = "static"
  /// the preload counts as a dead load (there is no release without time).
  StaticResult solve_static();

  // ---- probes and output ----
  /// Displacement (3 per watch point) at the watch points of the case file.
  std::vector<double> watch_displacements() const;
  /// Displacement at any point of the reference body (throws InputError outside it).
  std::array<double, 3> displacement_at(const std::array<double, 3>& reference_point) const;
  Energies energies() const;
  const std::vector<double>& displacement() const;  // 3 per FE node
  const std::vector<double>& velocity() const;
  const std::vector<double>& reference_positions() const;
  /// Writes an HDF5 + XDMF frame into dir (needs an MpiSession).
  void write_frame(const std::string& dir);

  // ---- checkpoint and restart ----
  /// Everything the next step reads, under "fem/": u, v, a, the interface forces held, time,
  /// step count, the work sums, the stable step with the power-iteration vector and the step it
  /// was estimated at (re-estimated every 500 steps: a restart must re-estimate at the same
  /// steps), and the frames written so far.
  void save_state(fsi::State& st) const;
  /// Restores save_state()'s state into a body built from the same case; frames continue in
  /// `dir`.
  void load_state(const fsi::State& st, const std::string& dir);
  /// The implicit coupling (PROTOCOL.md "Implicit windows"): keeps the dynamic state (u, v, a,
  /// loads, clock, energy sums) in memory at a window's start, and goes back to it when the
  /// fluid repeats the window. Frames are not touched: they are written for final states only.
  void keep_window_start();
  void restore_window_start();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fsi::fem
