#include "structure_fem/elastic_body.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "fsi/error.hpp"
#include "structure_fem/discretization.hpp"
#include "structure_fem/interface_selection.hpp"
#include "structure_fem/internal_force.hpp"
#include "structure_fem/material.hpp"
#include "structure_fem/time_integrator.hpp"

namespace fsi::fem {

using Where = std::function<std::string(const std::string&)>;

struct ElasticBody::Impl final : DynamicSystem {
  StructureConfig cfg;
  std::unique_ptr<Discretization> disc;
  const FeMesh* mesh = nullptr;
  std::unique_ptr<Material> material;
  std::unique_ptr<Material> linear;  // K0 for stiffness-proportional damping
  std::unique_ptr<TimeIntegrator> integrator;
  std::vector<char> fixed;
  std::vector<double> minv;     // inverse lumped mass per dof, 0 on fixed dofs
  std::vector<double> f_body;   // gravity + dead loads (constant)
  std::vector<double> f_iface;  // interface forces scattered to FE nodes
  std::vector<double> f_int, f_damp, scratch;
  InterfaceLayout layout;
  std::vector<PointLocation> watch;
  DynamicState state;
  double total_mass = 0;
  double dt_stable = 0;
  double t = 0;
  long n_steps = 0;
  double w_ext = 0, w_damp = 0;
  // The tangent of St. Venant-Kirchhoff stiffens in tension (by ~50% at 15% strain), so the
  // stable step is re-estimated every kRecheckSteps steps, warm-started from the last vector.
  static constexpr long kRecheckSteps = 500;
  long last_check = 0;
  std::vector<double> power_vector;
  // keep_window_start(): the state at the start of the window being iterated.
  struct Kept {
    DynamicState state;
    std::vector<double> f_iface, power_vector;
    double dt_stable = 0, t = 0, w_ext = 0, w_damp = 0;
    long n_steps = 0, last_check = 0;
  } kept;

  Impl(const StructureConfig& c, const Where& where) : cfg(c) {
    try {
      disc = std::make_unique<Discretization>(cfg.geometry);
    } catch (const InputError& e) {
      if (cfg.geometry.kind == GeometrySpec::Kind::mesh_file)
        throw InputError(where("structure.geometry.file") + ": structure.geometry.file = \"" +
                         cfg.geometry.mesh_file + "\": " + e.what());
      throw;
    }
    mesh = &disc->mesh();
    material = make_material(cfg.material, cfg.youngs_modulus, cfg.poisson_ratio);
    linear = make_material("linear_elastic", cfg.youngs_modulus, cfg.poisson_ratio);
    integrator = make_time_integrator(cfg.integrator);
    const std::size_t ndof = 3 * mesh->n_nodes;

    auto with_where = [&](const std::string& key, const std::function<void()>& f) {
      try {
        f();
      } catch (const InputError& e) {
        throw InputError(where(key) + ": " + e.what());
      }
    };
    with_where(cfg.fixed.key, [&] { fixed = fixed_dofs(*mesh, cfg.fixed); });
    with_where(cfg.wetted.key.empty() ? "structure.wetted" : cfg.wetted.key,
               [&] { layout = select_interface(*mesh, cfg.wetted, cfg.interface_depth); });

    // Lumped mass by row sums of the consistent mass matrix, m_a = rho * integral N_a. For the
    // Lagrange Q1 and Q2 elements every row sum is positive (tensor products of the positive 1D
    // weights 1/2,1/2 and 1/6,2/3,1/6), and on affine cells it equals Gauss-Lobatto nodal
    // quadrature; the serendipity Q2 element, whose corner row sums are negative, is not used.
    minv.assign(ndof, 0.0);
    f_body.assign(ndof, 0.0);
    for (std::size_t n = 0; n < mesh->n_nodes; ++n) {
      const double m = cfg.density * mesh->node_volume[n];
      total_mass += m;
      for (int d = 0; d < 3; ++d) {
        minv[3 * n + d] = fixed[3 * n + d] ? 0.0 : 1.0 / m;
        f_body[3 * n + d] = m * cfg.gravity[d];  // = rho g integral N_a: consistent
      }
    }
    for (std::size_t i = 0; i < cfg.loads.size(); ++i)
      with_where("structure.load[" + std::to_string(i) + "].faces",
                 [&] { add_face_load(*mesh, cfg.loads[i], f_body); });
    for (std::size_t i = 0; i < cfg.watch.size(); ++i)
      with_where("structure.watch[" + std::to_string(i) + "].point",
                 [&] { watch.push_back(disc->locate(cfg.watch[i].point)); });

    f_iface.assign(ndof, 0.0);
    f_int.assign(ndof, 0.0);
    f_damp.assign(ndof, 0.0);
    scratch.assign(ndof, 0.0);
    state.u.assign(ndof, 0.0);
    state.v.assign(ndof, 0.0);

    if (cfg.has_preload && cfg.analysis == "static") {
      // Without time there is no release: the preload is one more dead load.
      with_where("structure.preload.faces", [&] { add_face_load(*mesh, cfg.preload, f_body); });
    } else if (cfg.has_preload) {
      std::vector<double> f_pre;
      with_where("structure.preload.faces", [&] {
        f_pre = external_force();
        add_face_load(*mesh, cfg.preload, f_pre);
      });
      static_solve(f_pre);
      // Released at t = 0: the body starts bent and at rest, and the work of the removed
      // preload is not part of the run's energy account.
    }
    update_stable_step();
    integrator->initialize(*this, state);
  }

  std::vector<double> external_force() const {
    std::vector<double> f(f_body);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] += f_iface[i];
    return f;
  }

  StaticResult static_solve(const std::vector<double>& f_ext) {
    NewtonOptions opt;
    opt.load_steps = cfg.load_steps;
    StaticResult r = fem::solve_static(*mesh, *material, fixed, f_ext, state.u, opt);
    std::fill(state.v.begin(), state.v.end(), 0.0);
    return r;
  }

  // omega_max of the tangent at the current state, by power iteration on central differences of
  // the internal force (exact for the linear model, the local tangent for St. Venant-Kirchhoff).
  void update_stable_step(int iterations = 80) {
    const std::size_t ndof = state.u.size();
    std::vector<double> up(ndof), um(ndof), fp(ndof), fm(ndof);
    double umax = 0;
    for (double x : state.u) umax = std::max(umax, std::abs(x));
    const double h = 1e-7 * std::max(mesh->min_vertex_distance, umax);
    auto apply_k = [&](const double* x, double* y) {
      double xmax = 0;
      for (std::size_t i = 0; i < ndof; ++i) xmax = std::max(xmax, std::abs(x[i]));
      if (xmax == 0) {
        std::fill(y, y + ndof, 0.0);
        return;
      }
      const double eps = h / xmax;
      for (std::size_t i = 0; i < ndof; ++i) {
        up[i] = state.u[i] + eps * x[i];
        um[i] = state.u[i] - eps * x[i];
      }
      internal_force(*mesh, *material, up.data(), fp.data());
      internal_force(*mesh, *material, um.data(), fm.data());
      for (std::size_t i = 0; i < ndof; ++i) y[i] = (fp[i] - fm[i]) / (2 * eps);
    };
    const double omega = estimate_max_omega(apply_k, minv, iterations, &power_vector);
    last_check = n_steps;
    if (!(omega > 0)) throw RunError("cannot estimate the stable time step (no free node?)");
    dt_stable = cfg.time_step_safety * critical_time_step(omega, cfg.rayleigh_beta);
  }

  // ---- DynamicSystem ----
  const std::vector<double>& inverse_mass() const override { return minv; }
  void net_force(const double* u, const double* v, double* f) override {
    internal_force(*mesh, *material, u, f_int.data());
    const std::size_t n = f_int.size();
    const bool damped = cfg.rayleigh_alpha > 0 || cfg.rayleigh_beta > 0;
    if (damped) {
      // C v = alpha M v + beta K0 v (Rayleigh); K0 v is the linear internal force of v.
      if (cfg.rayleigh_beta > 0) {
        internal_force(*mesh, *linear, v, f_damp.data());
        for (std::size_t i = 0; i < n; ++i) f_damp[i] *= cfg.rayleigh_beta;
      } else {
        std::fill(f_damp.begin(), f_damp.end(), 0.0);
      }
      for (std::size_t i = 0; i < n; ++i)
        if (minv[i] > 0) f_damp[i] += cfg.rayleigh_alpha * v[i] / minv[i];
    }
    for (std::size_t i = 0; i < n; ++i)
      f[i] = f_body[i] + f_iface[i] - f_int[i] - (damped ? f_damp[i] : 0.0);
  }

  int advance(double dt) {
    if (!(dt > 0) || !std::isfinite(dt)) throw RunError("advance: time step must be > 0");
    if (n_steps - last_check >= kRecheckSteps) update_stable_step(12);
    // A dt at most 1% above the stable step is one step (the safety factor keeps the margin);
    // otherwise an estimate that moved by a hair would double the cost of a step.
    const int n = std::max(1, int(std::ceil(dt / dt_stable - 0.01)));
    const double h = dt / n;
    const std::size_t ndof = state.u.size();
    const bool damped = cfg.rayleigh_alpha > 0 || cfg.rayleigh_beta > 0;
    for (int k = 0; k < n; ++k) {
      std::copy(state.u.begin(), state.u.end(), scratch.begin());
      integrator->step(*this, state, h);
      // Work of the (constant) external forces and of damping over this step.
      double we = 0, wd = 0;
      for (std::size_t i = 0; i < ndof; ++i) {
        const double du = state.u[i] - scratch[i];
        we += (f_body[i] + f_iface[i]) * du;
        if (damped) wd += f_damp[i] * du;
      }
      w_ext += we;
      w_damp += wd;
      t += h;
      ++n_steps;
    }
    for (std::size_t i = 0; i < ndof; ++i)
      if (!std::isfinite(state.u[i]) || !std::isfinite(state.v[i]))
        throw RunError("structure state is not finite at t = " + std::to_string(t) + " s (node " +
                       std::to_string(i / 3) +
                       "); the step is unstable or the loads are not finite");
    return n;
  }

  std::array<double, 3> at(const PointLocation& p) const {
    std::array<double, 3> d{{0, 0, 0}};
    for (std::size_t k = 0; k < p.nodes.size(); ++k)
      for (int c = 0; c < 3; ++c) d[c] += p.weights[k] * state.u[3 * p.nodes[k] + c];
    return d;
  }
};

static std::string plain_where(const std::string&) { return "structure"; }

ElasticBody::ElasticBody(const CaseFile& c) {
  const StructureConfig cfg = read_structure_config(c);
  impl_ = std::make_unique<Impl>(cfg, [&c](const std::string& key) { return c.where(key); });
}
ElasticBody::ElasticBody(const StructureConfig& config)
    : impl_(std::make_unique<Impl>(config, plain_where)) {}
ElasticBody::~ElasticBody() = default;
ElasticBody::ElasticBody(ElasticBody&&) noexcept = default;

const StructureConfig& ElasticBody::config() const { return impl_->cfg; }
std::size_t ElasticBody::n_nodes() const { return impl_->mesh->n_nodes; }
std::size_t ElasticBody::n_cells() const { return impl_->mesh->n_cells; }
double ElasticBody::mass() const { return impl_->total_mass; }
double ElasticBody::volume() const { return impl_->mesh->volume(); }

std::size_t ElasticBody::n_interface_nodes() const { return impl_->layout.nodes.size(); }
std::size_t ElasticBody::n_interface_cells() const { return impl_->layout.fe_cells.size(); }
const std::vector<std::uint32_t>& ElasticBody::interface_cells() const {
  return impl_->layout.cells;
}
const std::vector<std::uint32_t>& ElasticBody::interface_fe_nodes() const {
  return impl_->layout.nodes;
}

void ElasticBody::interface_positions(double* xyz) const {
  const auto& X = impl_->mesh->X;
  const auto& u = impl_->state.u;
  const auto& nodes = impl_->layout.nodes;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int d = 0; d < 3; ++d) xyz[3 * k + d] = X[3 * nodes[k] + d] + u[3 * nodes[k] + d];
}

void ElasticBody::interface_velocities(double* v) const {
  const auto& nodes = impl_->layout.nodes;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int d = 0; d < 3; ++d) v[3 * k + d] = impl_->state.v[3 * nodes[k] + d];
}

void ElasticBody::set_interface_forces(const double* f) {
  const auto& nodes = impl_->layout.nodes;
  for (std::size_t k = 0; k < 3 * nodes.size(); ++k)
    if (!std::isfinite(f[k]))
      throw RunError("interface force " + std::to_string(k / 3) + " is not finite");
  // The acceleration at the current state must see the new load before the next kick; the
  // load enters linearly, so the change is added without another internal-force evaluation.
  auto& s = impl_->state;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int d = 0; d < 3; ++d) {
      const std::size_t i = 3 * nodes[k] + d;
      s.a[i] += impl_->minv[i] * (f[3 * k + d] - impl_->f_iface[i]);
      impl_->f_iface[i] = f[3 * k + d];
    }
}

double ElasticBody::stable_time_step() const { return impl_->dt_stable; }
int ElasticBody::advance(double dt) { return impl_->advance(dt); }
double ElasticBody::time() const { return impl_->t; }
long ElasticBody::steps() const { return impl_->n_steps; }

StaticResult ElasticBody::solve_static() {
  StaticResult r = impl_->static_solve(impl_->external_force());
  impl_->update_stable_step();
  impl_->integrator->initialize(*impl_, impl_->state);
  return r;
}

std::vector<double> ElasticBody::watch_displacements() const {
  std::vector<double> out;
  for (const auto& w : impl_->watch) {
    const auto d = impl_->at(w);
    out.insert(out.end(), d.begin(), d.end());
  }
  return out;
}

std::array<double, 3> ElasticBody::displacement_at(const std::array<double, 3>& p) const {
  return impl_->at(impl_->disc->locate(p));
}

Energies ElasticBody::energies() const {
  Energies e;
  const auto& s = impl_->state;
  for (std::size_t i = 0; i < s.v.size(); ++i)
    if (impl_->minv[i] > 0) e.kinetic += 0.5 * s.v[i] * s.v[i] / impl_->minv[i];
  e.strain = strain_energy(*impl_->mesh, *impl_->material, s.u.data());
  e.external_work = impl_->w_ext;
  e.damping_work = impl_->w_damp;
  return e;
}

const std::vector<double>& ElasticBody::displacement() const { return impl_->state.u; }
const std::vector<double>& ElasticBody::velocity() const { return impl_->state.v; }
const std::vector<double>& ElasticBody::reference_positions() const { return impl_->mesh->X; }

void ElasticBody::save_state(fsi::State& st) const {
  const Impl& m = *impl_;
  st.put("fem/u", m.state.u);
  st.put("fem/v", m.state.v);
  st.put("fem/a", m.state.a);
  st.put("fem/f_iface", m.f_iface);
  st.put("fem/power_vector", m.power_vector);
  st.put("fem/clock", std::vector<double>{m.t, m.dt_stable, m.w_ext, m.w_damp});
  st.put("fem/steps", std::vector<std::int64_t>{m.n_steps, m.last_check});
  st.put_text("fem/frames", m.disc->frames_state());
}

void ElasticBody::load_state(const fsi::State& st, const std::string& dir) {
  Impl& m = *impl_;
  const std::size_t ndof = m.state.u.size();
  m.state.u = st.get<double>("fem/u", ndof);
  m.state.v = st.get<double>("fem/v", ndof);
  m.state.a = st.get<double>("fem/a", ndof);
  m.f_iface = st.get<double>("fem/f_iface", ndof);
  m.power_vector = st.get<double>("fem/power_vector");
  const auto& c = st.get<double>("fem/clock", 4);
  m.t = c[0], m.dt_stable = c[1], m.w_ext = c[2], m.w_damp = c[3];
  const auto& n = st.get<std::int64_t>("fem/steps", 2);
  m.n_steps = n[0], m.last_check = n[1];
  m.disc->resume_frames(dir, "structure", st.text("fem/frames"));
}

void ElasticBody::keep_window_start() {
  Impl& m = *impl_;
  m.kept = {m.state, m.f_iface, m.power_vector, m.dt_stable, m.t,
            m.w_ext, m.w_damp,  m.n_steps,      m.last_check};
}

void ElasticBody::restore_window_start() {
  Impl& m = *impl_;
  const Impl::Kept& k = m.kept;
  m.state = k.state;
  m.f_iface = k.f_iface;
  m.power_vector = k.power_vector;
  m.dt_stable = k.dt_stable, m.t = k.t, m.w_ext = k.w_ext, m.w_damp = k.w_damp;
  m.n_steps = k.n_steps, m.last_check = k.last_check;
}

void ElasticBody::write_frame(const std::string& dir) {
  std::vector<double> vm(impl_->mesh->n_cells);
  cell_von_mises(*impl_->mesh, *impl_->material, impl_->state.u.data(), vm.data());
  impl_->disc->write_frame(dir, "structure", impl_->t, impl_->state.u.data(), impl_->state.v.data(),
                           vm.data());
}

}  // namespace fsi::fem
