#include "mps/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "mps/particle_refinement.hpp"
#include "mps/scheme.hpp"
#include "mps/shapes.hpp"

namespace mps {

namespace {

// What a vector of the case file is, for a plane (2D) scene in the x-z plane: the one rule of
// every program (fsi/dimension.hpp, docs/case_keys.md "Plane scenes").
enum class VecKind {
  Point,     // a position or box corner: [x, z], or [x, y, z] with y ignored (set to 0), so a
             // 3D case file runs as its x-z section with --set dimension=2
  Direction  // a velocity, amplitude or gravity: [x, z], or [x, y, z] with y = 0 (anything else
             // would push the water out of the plane: refused)
};

// A vector key (fsi::read_plane_vector): 3 numbers in 3D, in 2D 2 numbers [x, z] or 3 as
// VecKind says. The result has 3 components, y = 0 in 2D.
Vec3 read_vec(const fsi::CaseFile& cf, Dimension dim, const std::string& key, VecKind kind,
              const std::vector<double>* fallback = nullptr) {
  const auto v = fsi::read_plane_vector(
      cf, dim.d, key,
      kind == VecKind::Point ? fsi::PlaneVector::point : fsi::PlaneVector::direction, fallback);
  return {v[0], v[1], v[2]};
}

std::string fmt3(double a, double b, double c) {
  std::ostringstream s;
  s << "(" << a << ", " << b << ", " << c << ")";
  return s.str();
}

std::string fmt_num(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// " (coarsen 0.5 applied)" when coarsen scales the value quoted, so the number matches the file.
std::string coarsened(const fsi::CaseFile& cf) {
  const double co = cf.get_double("coarsen", 1.0);
  return co == 1.0 ? std::string() : " (coarsen " + fmt_num(co) + " applied)";
}

// Memory a scene needs per particle and per ghost cell, bytes: about twice the peak resident
// size measured (one thread, single resolution, the default k = 2.9: 735 B per particle with its
// neighbour lists, 433 B per ghost cell with the wall lists, from 32,000-91,000 particles and
// 27,000-671,000 cells), for the multi-resolution pairs and the corrected gradient's matrices.
// The neighbour lists grow as k^3 (fluid.radius_factor).
constexpr double kBytesPerParticle = 1500.0;
constexpr double kBytesPerCell = 900.0;
constexpr double kRadiusFactorMeasured = kDefaultRadiusFactor;

// Reads a static wall's shape. `cell` is its ghost-cell size: the shape's cell count is estimated
// from the geometry before anything is voxelised (`*cells_estimate`), and a tank's inner box is
// returned for the placement checks (`*tank`, when the shape is a tank).
std::unique_ptr<Shape> read_shape(const fsi::CaseFile& cf, Dimension dim, const std::string& w,
                                  const std::string& shape, double cell, double default_thickness,
                                  double* cells_estimate, Scene::Tank* tank) {
  // 2D: the shape's section in the x-z plane (shapes.hpp); its y extents are ignored.
  const auto active = [&](int a) { return !(dim.plane() && a == 1); };
  if (shape == "box" || shape == "tank") {
    const Vec3 lo = read_vec(cf, dim, w + ".min", VecKind::Point),
               hi = read_vec(cf, dim, w + ".max", VecKind::Point);
    for (int a = 0; a < 3; ++a)
      if (active(a))
        cf.require(hi[a] > lo[a], w + ".max", "must exceed " + w + ".min on every axis");
    const Vec3 size{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    if (shape == "box") {
      // fill_box: round(size / cell) cells per edge, at least one.
      *cells_estimate = 1.0;
      for (int a = 0; a < 3; ++a)
        if (active(a)) *cells_estimate *= std::max(1.0, std::round(size[a] / cell));
      return std::make_unique<BoxShape>(lo, size, dim);
    }
    const double t = cf.get_positive(w + ".thickness", default_thickness);
    // Cells larger than the water box cannot resolve its walls (a tank of a few cells).
    for (int a = 0; a < 3; ++a)
      if (active(a) && cell > size[a] * (1 + 1e-9))
        throw fsi::InputError(cf.where(w + ".cell_size") + ": " + w +
                              ".cell_size = " + fmt_num(cell) + " m" + coarsened(cf) +
                              ": larger than the tank's inner size " +
                              fmt3(size[0], size[1], size[2]) + " m; use cells of at most " +
                              fmt_num(dim.plane() ? std::min(size[0], size[2])
                                                  : std::min({size[0], size[1], size[2]})) +
                              " m");
    // TankShape::voxelise: the floor and four side walls (2D: two), ceil(t / cell) layers thick.
    const double T = std::max(1.0, std::ceil(t / cell - 1e-9)) * cell;
    const double shell = dim.plane()
                             ? (size[0] + 2 * T) * T + 2 * T * size[2]
                             : (size[0] + 2 * T) * (size[1] + 2 * T) * T +
                                   2 * T * (size[1] + 2 * T) * size[2] + 2 * size[0] * T * size[2];
    *cells_estimate = shell / dim.volume(cell);
    if (tank) *tank = {w, lo, hi};
    return std::make_unique<TankShape>(lo, size, t, dim);
  }
  if (shape == "cylinder") {
    const Vec3 base = read_vec(cf, dim, w + ".base", VecKind::Point);
    const std::string ax = cf.get_string(w + ".axis", "y");
    cf.require(ax == "x" || ax == "y" || ax == "z", w + ".axis", "must be \"x\", \"y\" or \"z\"");
    cf.require(!dim.plane() || ax == "y", w + ".axis",
               "must be \"y\" in dimension = 2 (the cylinder's section is a circle in the x-z "
               "plane)");
    // 2D: the length (along y) is not used; it may be given, as in the 3D file.
    const double r = cf.get_positive(w + ".radius"), len = dim.plane()
                                                               ? cf.get_positive(w + ".length", 1.0)
                                                               : cf.get_positive(w + ".length");
    // CylinderShape::voxelise: a square of (2 ceil(r / cell) + 2)^2 columns, round(len / cell)
    // cells long (an upper bound: the corners outside the circle are dropped).
    const double side = 2.0 * (std::ceil(r / cell) + 1.0);
    *cells_estimate = side * side * (dim.plane() ? 1.0 : std::max(1.0, std::round(len / cell)));
    return std::make_unique<CylinderShape>(base, ax[0] - 'x', r, len, dim);
  }
  cf.require(false, w + ".shape", "unknown shape (choose \"box\", \"tank\" or \"cylinder\")");
  return nullptr;
}
}  // namespace

bool Scene::inside_a_tank(const Vec3& p, double tol) const {
  for (const auto& t : tanks)
    if (p[0] >= t.lo[0] - tol && p[0] <= t.hi[0] + tol && p[1] >= t.lo[1] - tol &&
        p[1] <= t.hi[1] + tol && p[2] >= t.lo[2] - tol)
      return true;
  return false;
}

void Scene::check_body(const std::vector<double>& x,
                       const std::vector<std::uint32_t>& cells) const {
  const char* fix = "; move the structure ([structure] placement keys)";
  double size = 0;  // the body's extent, for the tolerances
  for (std::size_t q = 0; q + 3 < x.size(); q += 3)
    for (int a = 0; a < 3; ++a) size = std::max(size, std::abs(x[q + a] - x[a]));
  const double tol = 1e-9 * std::max(1.0, size);
  // A plane scene's body is its quadrilaterals extruded one metre deep about y = 0 (the tanks
  // and the domain have no depth): its nodes are checked in the x-z plane.
  const bool plane = solver->params().dimension.plane();
  for (std::size_t q = 0; q + 2 < x.size(); q += 3) {
    const Vec3 p{x[q], plane ? 0.0 : x[q + 1], x[q + 2]};
    if (!tanks.empty() && !inside_a_tank(p, tol)) {
      const auto& t = tanks[0];
      throw fsi::InputError("the structure's interface node at " + fmt3(p[0], p[1], p[2]) +
                            " lies outside the water box of the tank " + t.key + " (" +
                            fmt3(t.lo[0], t.lo[1], t.lo[2]) + " to " +
                            fmt3(t.hi[0], t.hi[1], t.hi[2]) +
                            ", open above): in its walls, below its floor or beside it" + fix);
    }
    for (int a = 0; a < 3; ++a)
      if (p[a] < domain_lo[a] - tol || p[a] > domain_hi[a] + tol)
        throw fsi::InputError(
            "the structure's interface node at " + fmt3(p[0], p[1], p[2]) +
            " lies outside the fluid domain " + fmt3(domain_lo[0], domain_lo[1], domain_lo[2]) +
            " to " + fmt3(domain_hi[0], domain_hi[1], domain_hi[2]) +
            " (fluid.domain_min / fluid.domain_max, by default the walls' extent)" + fix);
  }
  // A cell whose centre region lies in a wall: the body is inside the wall (the cell's own
  // quarter-size cube, so that a body resting on a wall, face to face, passes).
  for (std::size_t c = 0; c + 8 <= cells.size(); c += 8) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (int q = 0; q < 8; ++q)
      for (int a = 0; a < 3; ++a) {
        const double v = x[3 * std::size_t(cells[c + q]) + a];
        lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
      }
    const Vec3 m{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    const double half = 0.25 * std::min({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    for (std::size_t w = 0; w < wall_shapes.size(); ++w)
      if (wall_shapes[w]->overlaps_cube(m, half))
        throw fsi::InputError("the structure's interface cell at " + fmt3(m[0], m[1], m[2]) +
                              " lies inside wall " + wall_keys[w] + " (" +
                              wall_shapes[w]->describe() + ")" + fix);
  }
}

void PrescribedMotion::apply(Solver& s, double t) const {
  std::vector<double> x(x0.size()), v(x0.size()), acc(x0.size(), 0.0);
  if (table) {
    // A rigid translation along `direction` by the table's displacement (SPHERIC Test 19's
    // gate): its velocity and acceleration are the interpolant's own derivatives.
    const fsi::MotionTable::Sample m = table->at(t);
    for (std::size_t q = 0; q < x0.size(); q += 3)
      for (int a = 0; a < 3; ++a) {
        x[q + a] = x0[q + a] + m.s * direction[a];
        v[q + a] = m.v * direction[a];
        acc[q + a] = m.a * direction[a];
      }
    s.set_body_state(body, x, v, acc);
    return;
  }
  const double w = 2.0 * M_PI * frequency;
  for (std::size_t q = 0; q < x0.size(); q += 3)
    for (int a = 0; a < 3; ++a) {
      if (kind == "translate") {
        x[q + a] = x0[q + a] + velocity[a] * t;
        v[q + a] = velocity[a];
      } else {  // oscillate
        x[q + a] = x0[q + a] + amplitude[a] * std::sin(w * t);
        v[q + a] = amplitude[a] * w * std::cos(w * t);
        acc[q + a] = -amplitude[a] * w * w * std::sin(w * t);
      }
    }
  s.set_body_state(body, x, v, acc);
}

Scene build_scene(const fsi::CaseFile& cf) {
  Scene sc;
  sc.coarsen = cf.get_positive("coarsen", 1.0);
  sc.end_time = cf.get_positive("end_time");
  const double co = sc.coarsen;

  SolverParams prm;
  // The scene's dimension (dimension.hpp): 3, or 2 for the x-z plane, z up.
  const Dimension dim{fsi::read_dimension(cf)};
  prm.dimension = dim;
  const auto active = [&](int a) { return !(dim.plane() && a == 1); };  // 2D: x and z
  const std::vector<double> g_default{0.0, 0.0, -9.8};
  prm.gravity = read_vec(cf, dim, "gravity", VecKind::Direction, &g_default);
  prm.gravity_ramp_time = cf.get_double("fluid.gravity_ramp_time", 0.0);
  cf.require(prm.gravity_ramp_time >= 0.0, "fluid.gravity_ramp_time", "must be >= 0");
  prm.settle_time = cf.get_double("fluid.settle_time", 0.0);
  cf.require(prm.settle_time >= 0.0, "fluid.settle_time", "must be >= 0");
  prm.settle_damping = cf.get_double("fluid.settle_damping", 0.0);
  cf.require(prm.settle_damping >= 0.0, "fluid.settle_damping", "must be >= 0 (1/s)");
  cf.require(prm.settle_damping == 0.0 || prm.settle_time > 0.0, "fluid.settle_damping",
             "needs fluid.settle_time > 0");
  prm.density = cf.get_positive("fluid.density", 1000.0);
  prm.viscosity = cf.get_double("fluid.viscosity", 1.0e-6);
  cf.require(prm.viscosity >= 0.0, "fluid.viscosity", "must be >= 0");
  prm.sound_speed = cf.get_positive("fluid.sound_speed");
  prm.radius_factor = cf.get_positive("fluid.radius_factor", kDefaultRadiusFactor);
  cf.require(prm.radius_factor >= 1.5 && prm.radius_factor <= 5.0, "fluid.radius_factor",
             "must lie in [1.5, 5]");
  prm.surface_beta = cf.get_positive("fluid.surface_beta", 0.97);
  cf.require(prm.surface_beta < 1.0, "fluid.surface_beta", "must be < 1");
  prm.cfl = cf.get_positive("fluid.cfl", 0.2);
  cf.require(prm.cfl <= 1.0, "fluid.cfl", "must be <= 1");
  prm.dt_max = cf.get_positive("fluid.dt_max", prm.dt_max);
  const std::string neg = cf.get_string("fluid.negative_pressure", "clamp");
  cf.require(neg == "clamp" || neg == "keep", "fluid.negative_pressure",
             "choose \"clamp\" or \"keep\"");
  prm.clamp_negative_pressure = neg == "clamp";
  prm.artificial_viscosity = cf.get_double("fluid.artificial_viscosity", 0.0);
  cf.require(prm.artificial_viscosity >= 0.0 && prm.artificial_viscosity < 1.0,
             "fluid.artificial_viscosity", "must lie in [0, 1)");
  const std::string wp = cf.get_string("fluid.wall_pressure", "hydrostatic");
  cf.require(wp == "mirror" || wp == "hydrostatic" || wp == "particle", "fluid.wall_pressure",
             "choose \"mirror\", \"hydrostatic\" or \"particle\" (Eq. 35 as printed)");
  prm.wall_pressure = wp == "mirror"        ? SolverParams::WallPressure::Mirror
                      : wp == "hydrostatic" ? SolverParams::WallPressure::Hydrostatic
                                            : SolverParams::WallPressure::Particle;
  prm.wall_acceleration = cf.get_bool("fluid.wall_acceleration", true);
  const std::string wc = cf.get_string("fluid.wall_collision", "none");
  cf.require(wc == "none" || wc == "koshizuka", "fluid.wall_collision",
             "choose \"none\" or \"koshizuka\" (one-sided particle collision with walls)");
  const double cd = cf.get_double("fluid.collision_distance", 0.9);
  cf.require(cd > 0.0 && cd < 1.0, "fluid.collision_distance",
             "must lie in (0, 1): a fraction of (l_i + l_c) / 2");
  prm.collision_distance = wc == "koshizuka" ? cd : 0.0;
  const std::string cw = cf.get_string("fluid.collision_walls", "all");
  cf.require(cw == "all" || cw == "static", "fluid.collision_walls",
             "choose \"all\" or \"static\" (the tank's walls, not the bodies)");
  prm.collision_static_only = cw == "static";
  const std::string cp = cf.get_string("fluid.collision_particles", "all");
  cf.require(cp == "all" || cp == "surface", "fluid.collision_particles",
             "choose \"all\" or \"surface\" (free-surface particles only, Eq. 9)");
  prm.collision_surface_only = cp == "surface";
  prm.restitution = cf.get_double("fluid.restitution", 0.2);
  cf.require(prm.restitution >= 0.0 && prm.restitution <= 1.0, "fluid.restitution",
             "must lie in [0, 1]");
  const std::string grad = cf.get_string("fluid.pressure_gradient", "sum");
  cf.require(grad == "sum" || grad == "min_shift" || grad == "corrected", "fluid.pressure_gradient",
             "choose \"sum\" (Eq. 6), \"corrected\" or \"min_shift\"");
  prm.gradient_min_shift = grad == "min_shift";
  prm.gradient_correction = grad == "corrected";
  const std::string split = cf.get_string("fluid.virtual_split", "subcubes");
  cf.require(split == "subcubes" || split == "eight" || split == "seed", "fluid.virtual_split",
             "choose \"subcubes\", \"eight\" or \"seed\"");
  prm.adaptive_split = split == "subcubes";
  prm.split_offset_scale = split == "seed" ? 0.5 : 1.0;
  prm.reorder_interval = static_cast<int>(cf.get_int("fluid.reorder_interval", 10));
  cf.require(prm.reorder_interval >= 0, "fluid.reorder_interval", "must be >= 0");
  read_fluid_scheme(cf, prm);  // fluid.scheme and its operators (scheme.cc)

  // ---- walls: shapes voxelised into ghost cells ----
  // Fluid regions are read first for the largest spacing (the default cell size).
  const std::size_t nreg = cf.count("fluid.region");
  if (nreg == 0) throw fsi::InputError(cf.path() + ": [[fluid.region]]: no fluid region given");
  double lmax = 0.0;
  for (std::size_t r = 0; r < nreg; ++r)
    lmax = std::max(lmax, co * cf.get_positive("fluid.region[" + std::to_string(r) + "].spacing"));

  // ---- the scene's size, estimated before anything is allocated ----
  // Particles: the lattice of each region (an upper bound: overlaps and carved cells are left
  // out later). Counted in double: a tiny spacing must not overflow the counters.
  double n_particles = 0, n_region_max = 0;
  std::string region_max_key;
  for (std::size_t r = 0; r < nreg; ++r) {
    const std::string k = "fluid.region[" + std::to_string(r) + "]";
    const double l = co * cf.get_positive(k + ".spacing");
    const Vec3 lo = read_vec(cf, dim, k + ".min", VecKind::Point),
               hi = read_vec(cf, dim, k + ".max", VecKind::Point);
    double n = 1.0;
    for (int a = 0; a < 3; ++a)
      if (active(a)) n *= std::max(0.0, std::floor((hi[a] - lo[a]) / l + 1e-6));
    n_particles += n;
    if (n > n_region_max) n_region_max = n, region_max_key = k + ".spacing";
  }
  double n_cells = 0, n_wall_max = 0;
  std::string wall_max_key;
  const double reach = std::max(1.0, std::pow(prm.radius_factor / kRadiusFactorMeasured, 3));
  auto size_check = [&]() {
    const double bp = reach * kBytesPerParticle * n_particles, bc = reach * kBytesPerCell * n_cells;
    const double bytes = bp + bc;
    const bool particles = bp >= bc;
    std::string key = particles ? region_max_key : wall_max_key;
    if (cf.has("coarsen") && co < 1.0) key = "coarsen";
    std::ostringstream what;
    what.precision(3);
    what << "fluid: about " << n_particles << " particles";
    if (n_cells > 0) what << " and " << n_cells << " ghost cells";
    cf.check_memory(what.str(), bytes, key);
  };
  size_check();  // the particles alone, before the walls' estimates are even read

  std::vector<WallInfo> walls;
  std::vector<std::unique_ptr<Shape>> shapes;  // static walls only, for the overlap check
  std::vector<std::string> shape_keys;
  GhostCells cells;
  cells.dim = dim;
  struct MovingBox {
    std::string key, name;
    bool no_slip;
    Vec3 lo, size;
    double cell;
    PrescribedMotion motion;
  };
  std::vector<MovingBox> moving;
  const std::size_t nwall = cf.count("fluid.wall");
  for (std::size_t wi = 0; wi < nwall; ++wi) {
    const std::string w = "fluid.wall[" + std::to_string(wi) + "]";
    const std::string name = cf.get_string(w + ".name", "wall" + std::to_string(wi));
    const std::string shape = cf.get_string(w + ".shape");
    const std::string cond = cf.get_string(w + ".condition", "slip");
    cf.require(cond == "slip" || cond == "no_slip", w + ".condition",
               "choose \"slip\" or \"no_slip\"");
    const double cell = co * cf.get_positive(w + ".cell_size", lmax / co);
    const std::string motion = cf.get_string(w + ".motion", "none");
    cf.require(
        motion == "none" || motion == "translate" || motion == "oscillate" || motion == "table",
        w + ".motion", "choose \"none\", \"translate\", \"oscillate\" or \"table\"");
    const double thick = co * cf.get_positive(w + ".thickness", prm.radius_factor * lmax / co);
    // A cell wider than the coarsest particles' reach k l_max is one point to them: the wall
    // between two cell centres is not seen (Eq. 29-34 integrate it over the cell's sub-points).
    if (cell > prm.radius_factor * lmax * (1 + 1e-9))
      throw fsi::InputError(
          cf.where(w + ".cell_size") + ": " + w + ".cell_size = " + fmt_num(cell) + " m" +
          coarsened(cf) +
          ": larger than the particles' reach k l = " + fmt_num(prm.radius_factor * lmax) +
          " m (fluid.radius_factor x the largest spacing); use cells of at most "
          "that");
    if (motion != "none") {
      cf.require(shape == "box", w + ".shape", "a moving wall must be a \"box\"");
      Vec3 lo = read_vec(cf, dim, w + ".min", VecKind::Point),
           hi = read_vec(cf, dim, w + ".max", VecKind::Point);
      for (int a = 0; a < 3; ++a)
        if (active(a))
          cf.require(hi[a] > lo[a], w + ".max", "must exceed " + w + ".min on every axis");
      // 2D: the box's hexahedra span one metre of depth about y = 0, so that a hexahedron's
      // volume is its section's area (per metre of depth) and its centroid lies at y = 0.
      if (dim.plane()) lo[1] = -0.5, hi[1] = 0.5;
      MovingBox mb{w,    name, cond == "no_slip", lo, {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]},
                   cell, {}};
      mb.motion.kind = motion;
      if (motion == "translate") {
        mb.motion.velocity = read_vec(cf, dim, w + ".velocity", VecKind::Direction);
      } else if (motion == "table") {
        // The file relative to the case file's folder (as every reference file).
        std::string file = cf.get_string(w + ".table");
        const std::string dir = std::filesystem::path(cf.path()).parent_path().string();
        if (file.empty() || file[0] != '/') file = (dir.empty() ? "." : dir) + "/" + file;
        try {
          mb.motion.table =
              std::make_shared<const fsi::MotionTable>(fsi::MotionTable::load(file, w + ".table"));
        } catch (const fsi::InputError& e) {
          throw fsi::InputError(cf.where(w + ".table") + ": " + e.what());
        }
        const std::vector<double> up{0.0, 0.0, 1.0};
        Vec3 d = read_vec(cf, dim, w + ".direction", VecKind::Direction, &up);
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        cf.require(len > 0 && std::isfinite(len), w + ".direction", "must be a non-zero vector");
        for (double& c : d) c /= len;
        mb.motion.direction = d;
      } else {
        mb.motion.amplitude = read_vec(cf, dim, w + ".amplitude", VecKind::Direction);
        mb.motion.frequency = cf.get_positive(w + ".frequency");
      }
      double est = 1.0;
      for (int a = 0; a < 3; ++a)
        if (active(a)) est *= std::max(1.0, std::round(mb.size[a] / cell));
      n_cells += est;
      if (est > n_wall_max) n_wall_max = est, wall_max_key = w + ".cell_size";
      size_check();
      moving.push_back(mb);
      // Checked against the fluid at its initial position like a static wall.
      shapes.push_back(std::make_unique<BoxShape>(mb.lo, mb.size, dim));
      shape_keys.push_back(w);
      continue;
    }
    double est = 0.0;
    Scene::Tank tank;
    auto s = read_shape(cf, dim, w, shape, cell, thick, &est, &tank);
    n_cells += est;
    if (est > n_wall_max) n_wall_max = est, wall_max_key = w + ".cell_size";
    size_check();
    if (!tank.key.empty()) sc.tanks.push_back(tank);
    const std::size_t before = cells.size();
    s->voxelise(cell, static_cast<std::int32_t>(walls.size()), cells);
    if (cells.size() == before)
      throw fsi::InputError(cf.where(w + ".shape") + ": " + w + ": " + s->describe() +
                            " gives no ghost cells at cell_size " + std::to_string(cell));
    walls.push_back({name, cond == "no_slip", false});
    shapes.push_back(std::move(s));
    shape_keys.push_back(w);
  }

  // ---- fluid regions: boxes filled with a cubic lattice, earlier regions take precedence ----
  Particles parts;
  struct Box {
    Vec3 lo, hi;
  };
  std::vector<Box> placed;
  double lo_all[3] = {1e300, 1e300, 1e300}, hi_all[3] = {-1e300, -1e300, -1e300};
  for (std::size_t r = 0; r < nreg; ++r) {
    const std::string k = "fluid.region[" + std::to_string(r) + "]";
    const double l = co * cf.get_positive(k + ".spacing");
    const Vec3 lo = read_vec(cf, dim, k + ".min", VecKind::Point),
               hi = read_vec(cf, dim, k + ".max", VecKind::Point);
    for (int a = 0; a < 3; ++a)
      if (active(a))
        cf.require(hi[a] > lo[a], k + ".max", "must exceed " + k + ".min on every axis");
    const std::vector<double> v_default{0, 0, 0};
    const Vec3 vel = read_vec(cf, dim, k + ".velocity", VecKind::Direction, &v_default);
    const bool carve = cf.get_bool(k + ".carve_walls", false);
    int n[3];
    for (int a = 0; a < 3; ++a) {
      n[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / l + 1e-6));
      // A region thinner than one spacing has no particles: an empty region is an error below.
    }
    if (dim.plane()) n[1] = 1;  // the square lattice of the x-z plane, at y = 0
    std::size_t added = 0;
    const double half = 0.5 * l, eps = 1e-9;
    for (int kz = 0; kz < n[2]; ++kz)
      for (int ky = 0; ky < n[1]; ++ky)
        for (int kx = 0; kx < n[0]; ++kx) {
          // The lattice is centred in the box: any remainder is split between both sides.
          const Vec3 p{
              lo[0] + 0.5 * (hi[0] - lo[0] - n[0] * l) + (kx + 0.5) * l,
              dim.plane() ? 0.0 : lo[1] + 0.5 * (hi[1] - lo[1] - n[1] * l) + (ky + 0.5) * l,
              lo[2] + 0.5 * (hi[2] - lo[2] - n[2] * l) + (kz + 0.5) * l};
          bool taken = false;
          for (const auto& b : placed) {
            bool ov = true;
            for (int a = 0; a < 3; ++a)
              if (active(a) && (p[a] + half <= b.lo[a] + eps || p[a] - half >= b.hi[a] - eps))
                ov = false;
            if (ov) taken = true;
          }
          if (taken) continue;
          bool in_wall = false;
          for (std::size_t s = 0; s < shapes.size() && !in_wall; ++s) {
            if (!shapes[s]->overlaps_cube(p, half * (1 - 1e-6))) continue;
            if (carve) {
              in_wall = true;
              continue;
            }
            throw fsi::InputError(cf.where(k + ".min") + ": " + k + ": particle at " +
                                  fmt3(p[0], p[1], p[2]) + " overlaps wall " + shape_keys[s] +
                                  " (" + shapes[s]->describe() +
                                  "); move the region or set carve_walls = true");
          }
          if (in_wall) continue;
          // Water outside every tank falls out of the scene (the default domain grows to hold
          // it): refuse it. Above the rim, inside the footprint, it falls into the tank.
          if (!sc.tanks.empty() && !sc.inside_a_tank(p, 1e-9))
            throw fsi::InputError(
                cf.where(k + ".min") + ": " + k + ": particle at " + fmt3(p[0], p[1], p[2]) +
                " lies outside the tank " + sc.tanks[0].key + " (inner box " +
                fmt3(sc.tanks[0].lo[0], sc.tanks[0].lo[1], sc.tanks[0].lo[2]) + " to " +
                fmt3(sc.tanks[0].hi[0], sc.tanks[0].hi[1], sc.tanks[0].hi[2]) + "); move " + k +
                ".min / .max inside it");
          parts.add(p[0], p[1], p[2], l);
          parts.vx.back() = vel[0];
          parts.vy.back() = vel[1];
          parts.vz.back() = vel[2];
          ++added;
          for (int a = 0; a < 3; ++a) {
            lo_all[a] = std::min(lo_all[a], p[a] - half);
            hi_all[a] = std::max(hi_all[a], p[a] + half);
          }
        }
    if (added == 0)
      throw fsi::InputError(cf.where(k + ".min") + ": " + k +
                            ": the region holds no particles (empty, thinner than one spacing of " +
                            std::to_string(l) + " m, or covered by earlier regions / walls)");
    placed.push_back({lo, hi});
  }

  // ---- refinement zones (particle_refinement.hpp): boxes that keep particles at a spacing ----
  // Every spacing a particle can have (regions and zones) must be an integer multiple of every
  // finer zone spacing, so that m^d children tile their parent's cell (mass and volume exact).
  const std::size_t nzone = cf.count("fluid.refinement_zone");
  std::vector<std::pair<double, std::string>> level_keys;  // spacing, the key that sets it
  for (std::size_t r = 0; r < nreg; ++r) {
    const std::string k = "fluid.region[" + std::to_string(r) + "].spacing";
    level_keys.push_back({co * cf.get_positive(k), k});
  }
  for (std::size_t z = 0; z < nzone; ++z) {
    const std::string k = "fluid.refinement_zone[" + std::to_string(z) + "]";
    RefinementZone zone;
    // A box (min, max), or the water within `distance` of a moving body (body, distance).
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};
    const MovingBox* followed = nullptr;
    if (cf.has(k + ".body")) {
      zone.body = cf.get_string(k + ".body");
      cf.require(!cf.has(k + ".min") && !cf.has(k + ".max"), k + ".body",
                 "a zone is a box (min, max) or follows a body (body, distance), not both");
      for (const auto& mb : moving)
        if (mb.name == zone.body) followed = &mb;
      std::string names;
      for (const auto& mb : moving) names += "\"" + mb.name + "\", ";
      cf.require(followed || zone.body == "structure", k + ".body",
                 "not a moving wall of this case; choose " + names +
                     "or \"structure\" (the coupled structure's wall)");
      zone.distance = cf.get_positive(k + ".distance");
    } else {
      lo = read_vec(cf, dim, k + ".min", VecKind::Point);
      hi = read_vec(cf, dim, k + ".max", VecKind::Point);
      for (int a = 0; a < 3; ++a)
        if (active(a))
          cf.require(hi[a] > lo[a], k + ".max", "must exceed " + k + ".min on every axis");
      cf.require(!cf.has(k + ".distance"), k + ".distance", "is for a zone that follows a body");
      // A box no water can reach refines nothing: outside every tank's water box (open above).
      bool meets = sc.tanks.empty();
      for (const auto& t : sc.tanks) {
        bool overlap = hi[2] > t.lo[2];
        for (int a = 0; a < 2; ++a)
          if (active(a) && (hi[a] <= t.lo[a] || lo[a] >= t.hi[a])) overlap = false;
        meets = meets || overlap;
      }
      if (!meets) {
        const auto& t = sc.tanks[0];
        throw fsi::InputError(
            cf.where(k + ".min") + ": " + k + ": the box " + fmt3(lo[0], lo[1], lo[2]) + " to " +
            fmt3(hi[0], hi[1], hi[2]) + " lies outside the tank " + t.key + " (inner box " +
            fmt3(t.lo[0], t.lo[1], t.lo[2]) + " to " + fmt3(t.hi[0], t.hi[1], t.hi[2]) +
            ", open above): no water reaches it; move " + k + ".min / .max inside it");
      }
    }
    zone.lo = lo, zone.hi = hi;
    zone.spacing = co * cf.get_positive(k + ".spacing");
    cf.require(zone.spacing < lmax * (1 - 1e-9), k + ".spacing",
               "must be finer than the coarsest region spacing " + fmt_num(lmax) + " m" +
                   coarsened(cf) + " (a zone refines, it never coarsens)");
    // The default band: one coarsest spacing, so that the children of a particle split just
    // inside the box (they reach (L - l) / 2 beyond it) and a particle oscillating across the face
    // by up to that much are not merged back.
    zone.band = co * cf.get_double(k + ".band", lmax / co);
    cf.require(zone.band >= 0.0, k + ".band", "must be >= 0 (m)");
    level_keys.push_back({zone.spacing, k + ".spacing"});
    prm.refinement_zones.push_back(zone);
    // Memory: the zone can hold up to its box's volume in children (an upper bound, as the
    // regions' lattices are); a body zone up to the body's box grown by the distance (a coupled
    // structure's size is not known here: not counted).
    double nz = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (!active(a)) continue;
      const double ext = !zone.body.empty()
                             ? (followed ? followed->size[a] + 2.0 * zone.distance : 0.0)
                             : hi[a] - lo[a];
      nz *= std::max(0.0, std::floor(ext / zone.spacing + 1e-6));
    }
    n_particles += nz;
    if (nz > n_region_max) n_region_max = nz, region_max_key = k + ".spacing";
    size_check();
  }
  prm.refinement_interval = static_cast<int>(cf.get_int("fluid.refinement_interval", 1));
  cf.require(prm.refinement_interval >= 1, "fluid.refinement_interval",
             "must be >= 1 (steps between refinement stages)");
  for (std::size_t z = 0; z < nzone; ++z) {
    const std::string k = "fluid.refinement_zone[" + std::to_string(z) + "].spacing";
    const double s = prm.refinement_zones[z].spacing;
    for (const auto& lk : level_keys) {
      if (!(lk.first > s * (1 + 1e-9))) continue;
      const double r = lk.first / s, m = std::round(r);
      cf.require(std::fabs(r - m) <= 1e-9 * m, k,
                 "the spacing " + fmt_num(lk.first) + " m of " + lk.second + coarsened(cf) +
                     " is " + fmt_num(r) + " times the zone's " + fmt_num(s) +
                     " m; a coarse particle splits into m x m (3D: m^3) children only for an "
                     "integer ratio m");
    }
  }

  // Domain: particles leaving it stop the run. Default: the walls' and fluid's extent plus a
  // margin of the wall thickness (a leak through a wall shows as a particle leaving it).
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const double h = 0.5 * cells.l[c];
    lo_all[0] = std::min(lo_all[0], cells.x[c] - h),
    hi_all[0] = std::max(hi_all[0], cells.x[c] + h);
    lo_all[1] = std::min(lo_all[1], cells.y[c] - h),
    hi_all[1] = std::max(hi_all[1], cells.y[c] + h);
    lo_all[2] = std::min(lo_all[2], cells.z[c] - h),
    hi_all[2] = std::max(hi_all[2], cells.z[c] + h);
  }
  const std::vector<double> dlo_default{lo_all[0], lo_all[1], lo_all[2]},
      dhi_default{hi_all[0], hi_all[1], hi_all[2] + 10.0};
  Vec3 dlo = read_vec(cf, dim, "fluid.domain_min", VecKind::Point, &dlo_default);
  Vec3 dhi = read_vec(cf, dim, "fluid.domain_max", VecKind::Point, &dhi_default);
  if (dim.plane()) dlo[1] = dhi[1] = 0.0;  // every particle stays at y = 0
  prm.domain_lo = dlo;
  prm.domain_hi = dhi;
  // An explicit domain that leaves particles out would stop the run at its first step.
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double x = a == 0 ? parts.x[i] : a == 1 ? parts.y[i] : parts.z[i];
      if (x >= dlo[a] && x <= dhi[a]) continue;
      const std::string key = x < dlo[a] ? "fluid.domain_min" : "fluid.domain_max";
      const auto& d = x < dlo[a] ? dlo : dhi;
      throw fsi::InputError(cf.where(key) + ": " + key + " = " + fmt3(d[0], d[1], d[2]) +
                            ": the fluid particle at " + fmt3(parts.x[i], parts.y[i], parts.z[i]) +
                            " lies outside the domain; widen it or move the fluid");
    }

  // A box zone outside the domain refines nothing either (a scene without a tank).
  for (std::size_t z = 0; z < nzone; ++z) {
    const auto& zone = prm.refinement_zones[z];
    if (!zone.body.empty()) continue;
    for (int a = 0; a < 3; ++a)
      if (active(a) && (zone.hi[a] <= dlo[a] || zone.lo[a] >= dhi[a])) {
        const std::string k = "fluid.refinement_zone[" + std::to_string(z) + "]";
        throw fsi::InputError(
            cf.where(k + ".min") + ": " + k + ": the box " +
            fmt3(zone.lo[0], zone.lo[1], zone.lo[2]) + " to " +
            fmt3(zone.hi[0], zone.hi[1], zone.hi[2]) + " lies outside the fluid domain " +
            fmt3(dlo[0], dlo[1], dlo[2]) + " to " + fmt3(dhi[0], dhi[1], dhi[2]) +
            " (fluid.domain_min / fluid.domain_max, by default the walls' extent): no water "
            "reaches it; move " +
            k + ".min / .max inside it");
      }
  }
  sc.domain_lo = prm.domain_lo;
  sc.domain_hi = prm.domain_hi;
  sc.wall_shapes = std::move(shapes);
  sc.wall_keys = std::move(shape_keys);
  sc.solver = std::make_unique<Solver>(prm, std::move(parts), walls, std::move(cells));
  for (auto& mb : moving) {
    std::array<int, 3> n;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, (int)std::lround(mb.size[a] / mb.cell));
    if (dim.plane()) n[1] = 1;  // one hexahedron through the unit depth
    std::vector<double> nodes;
    std::vector<std::uint32_t> hexes;
    box_hexahedra(mb.lo, mb.size, n, nodes, hexes);
    // The box's face normals for the mirror wall pressure (constant under translation).
    std::vector<double> normals;
    const Vec3 hi{mb.lo[0] + mb.size[0], mb.lo[1] + mb.size[1], mb.lo[2] + mb.size[2]};
    for (std::size_t h = 0; h < hexes.size(); h += 8) {
      Vec3 c{0, 0, 0};
      for (int q = 0; q < 8; ++q)
        for (int a = 0; a < 3; ++a) c[a] += 0.125 * nodes[3 * hexes[h + q] + a];
      const auto nrm = box_face_normal(mb.lo, hi, c, dim);
      normals.insert(normals.end(), nrm.begin(), nrm.end());
    }
    mb.motion.x0 = nodes;
    mb.motion.body = sc.solver->add_hex_body(mb.name, mb.no_slip, nodes, hexes, normals);
    sc.motions.push_back(mb.motion);
  }
  sc.wall_volume.assign(sc.solver->walls().size(), 0.0);
  const auto& gc = sc.solver->cells();
  for (std::size_t c = 0; c < gc.size(); ++c) sc.wall_volume[gc.wall[c]] += gc.volume[c];
  sc.apply_motions(0.0);
  return sc;
}

}  // namespace mps
