#include "structure_fem/structure_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "structure_fem/material.hpp"
#include "structure_fem/time_integrator.hpp"

namespace fsi::fem {

int parse_face(const std::string& s) {
  static const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int i = 0; i < 6; ++i)
    if (s == names[i]) return i;
  if (s.empty() || s.size() > 9) return -1;
  for (char ch : s)
    if (ch < '0' || ch > '9') return -1;
  return std::stoi(s);
}

namespace {

// Memory per element, bytes: the peak resident size of structure_fem on the cantilever,
// measured 42 kB per Q1 element (2,220 and 17,760 elements: 250 and 901 MB) and 440 kB per Q2
// element (2,220: 1,132 MB over a base of about 160 MB), with a margin: deal.II's mesh and DoF
// handler, the element data at every quadrature point, the vectors and the output buffers.
constexpr double kBytesPerQ1Element = 55e3;
constexpr double kBytesPerQ2Element = 550e3;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// A string array (or a single string) of face names / ids. An integer array is accepted too.
// A plane body (dim 2) has no y faces.
FaceSet read_faces(const CaseFile& c, const std::string& key, bool required, int dim) {
  FaceSet fs;
  fs.key = key;
  if (!c.has(key)) {
    if (required) throw InputError(c.path() + ": missing key " + key);
    return fs;
  }
  std::vector<std::string> items;
  if (c.has(key + "[0]")) {
    for (std::size_t i = 0; c.has(key + "[" + std::to_string(i) + "]"); ++i) {
      const std::string k = key + "[" + std::to_string(i) + "]";
      try {
        items.push_back(c.get_string(k));
      } catch (const InputError&) {
        items.push_back(std::to_string(c.get_int(k)));
      }
    }
    c.mark_used(key);
  } else {
    try {
      items.push_back(c.get_string(key));
    } catch (const InputError&) {
      c.get_doubles(key);  // an empty array: accepted here, rejected below where required
    }
  }
  for (const auto& s : items) {
    const int id = parse_face(s);
    c.require(id >= 0, key,
              "'" + s + "' is neither a box face (x-, x+, y-, y+, z-, z+) nor a boundary id");
    c.require(dim == 3 || (s != "y-" && s != "y+"), key,
              "'" + s +
                  "': a plane (dimension = 2) body in the x-z plane has the edges x-, x+, "
                  "z-, z+ only");
    fs.ids.push_back(id);
  }
  return fs;
}

FaceLoad read_load(const CaseFile& c, const std::string& prefix, int dim) {
  FaceLoad l;
  l.faces = read_faces(c, prefix + ".faces", true, dim);
  c.require(!l.faces.ids.empty(), prefix + ".faces", "name at least one face");
  l.force = read_plane_vector(c, dim, prefix + ".force", PlaneVector::direction);
  return l;
}

}  // namespace

StructureConfig read_structure_config(const CaseFile& c) {
  StructureConfig s;
  s.case_path = c.path();
  const std::string solver = c.get_string("structure.solver", "fem");
  c.require(solver == "fem", "structure.solver", "this is the \"fem\" solver");
  // Plane strain (dimension = 2): the body is a rectangle (or a quadrilateral mesh) in the x-z
  // plane, one metre deep along y; box origin, size and cells are points of the 2D rule
  // (fsi/dimension.hpp: [x, z], or [x, y, z] with y ignored), the depth one metre and one cell.
  const int dim = read_dimension(c);
  s.dimension = dim;
  const std::vector<double> zero{0, 0, 0};

  // ---- geometry ----
  const double coarsen = c.get_positive("coarsen", 1.0);
  const std::string type = c.get_string("structure.geometry.type", "box");
  GeometrySpec& g = s.geometry;
  g.dim = dim;
  if (type == "box") {
    g.kind = GeometrySpec::Kind::box;
    g.origin =
        read_plane_vector(c, dim, "structure.geometry.origin", PlaneVector::point, &zero, 0.0);
    g.size = read_plane_vector(c, dim, "structure.geometry.size", PlaneVector::point, nullptr,
                               1.0);  // 2D: 1 m of depth
    for (int d = 0; d < 3; ++d)
      c.require(g.size[d] > 0, "structure.geometry.size", "every extent must be > 0");
    const auto cells =
        read_plane_vector(c, dim, "structure.geometry.cells", PlaneVector::point, nullptr, 1.0);
    // A fluid resolution study (coupled scenes) may hold the structure's mesh fixed, so that
    // the fluid's discretisation error is not mixed with the mesh's (a thin plate of one Q1
    // element through its thickness locks in bending).
    const bool follow = c.get_bool("structure.geometry.coarsen", true);
    double n[3];
    for (int d = 0; d < 3; ++d) {
      c.require(cells[d] >= 1 && cells[d] == std::floor(cells[d]) && cells[d] < 1e5,
                "structure.geometry.cells",
                dim == 3 ? "expected three integers >= 1" : "expected two integers >= 1 ([x, z])");
      // coarsen multiplies the element size: fewer cells, at least one per direction.
      n[d] = follow ? std::max(1.0, std::round(cells[d] / coarsen)) : cells[d];
    }
    if (dim == 2) n[1] = 1;  // the depth is not meshed
    // The mesh's size before deal.II builds it (a tiny coarsen would otherwise end in
    // std::bad_alloc): elements, nodes of the Q1 / Q2 lattice, and memory per element.
    const int order = int(c.get_int("structure.element_order", 1));
    const double elements = n[0] * n[1] * n[2];
    double nodes = 1;
    for (int d = 0; d < 3; ++d)
      if (dim == 3 || d != 1) nodes *= (order == 2 ? 2 : 1) * n[d] + 1;
    std::ostringstream what;
    what.precision(3);
    what << "structure: " << n[0] << " x ";
    if (dim == 3) what << n[1] << " x ";
    what << n[2] << " = " << elements << " elements, " << 3 * nodes << " degrees of freedom";
    // A plane element: scaled from the measured hexahedra by its element data (Gauss points x
    // nodes), 1/4 (Q1) or 1/9 (Q2) of a hexahedron's; an estimate, not measured in 2D.
    const double per_element =
        (order == 2 ? kBytesPerQ2Element : kBytesPerQ1Element) / (dim == 3     ? 1.0
                                                                  : order == 2 ? 9.0
                                                                               : 4.0);
    c.check_memory(
        what.str(), elements * per_element,
        follow && c.has("coarsen") && coarsen < 1 ? "coarsen" : "structure.geometry.cells");
    for (int d = 0; d < 3; ++d) g.cells[d] = int(n[d]);
  } else if (type == "mesh") {
    g.kind = GeometrySpec::Kind::mesh_file;
    g.mesh_file = c.get_string("structure.geometry.file");
    // Relative paths are relative to the case file, so a case folder can be moved as a whole.
    if (!g.mesh_file.empty() && g.mesh_file[0] != '/') {
      const auto slash = c.path().find_last_of('/');
      if (slash != std::string::npos) g.mesh_file = c.path().substr(0, slash + 1) + g.mesh_file;
    }
    g.scale = c.get_positive("structure.geometry.scale", 1.0);
    // A mesh file's size is the file's: not estimated, but limits.max_memory_gb is still known.
    c.memory_limit_bytes();
  } else {
    c.require(false, "structure.geometry.type", "expected \"box\" or \"mesh\"");
  }
  g.degree = int(c.get_int("structure.element_order", 1));
  c.require(g.degree == 1 || g.degree == 2, "structure.element_order",
            dim == 3 ? "expected 1 (8-node) or 2 (27-node)" : "expected 1 (4-node) or 2 (9-node)");

  // ---- material ----
  s.material = c.get_string("structure.material", "saint_venant_kirchhoff");
  const auto mats = material_names();
  c.require(std::find(mats.begin(), mats.end(), s.material) != mats.end(), "structure.material",
            "unknown material (known: " + join(mats) + ")");
  s.youngs_modulus = c.get_positive("structure.youngs_modulus");
  s.density = c.get_positive("structure.density");
  s.poisson_ratio = c.get_double("structure.poisson_ratio");
  c.require(s.poisson_ratio > -1 && s.poisson_ratio < 0.5, "structure.poisson_ratio",
            "must lie in (-1, 0.5): 0.5 is incompressible, which this solver cannot represent");

  // ---- boundaries ----
  s.fixed = read_faces(c, "structure.fixed", false, dim);
  if (s.fixed.ids.empty())
    throw InputError(c.where("structure.fixed") +
                     ": structure.fixed: no fixed face: a floating body needs another solver "
                     "(structure.solver = \"rigid\"); fix at least one face, e.g. [\"z-\"]");
  s.wetted = read_faces(c, "structure.wetted", false, dim);
  s.interface_depth = c.get_double("structure.interface_depth", 0.0);
  c.require(s.interface_depth >= 0, "structure.interface_depth", "must be >= 0");

  // ---- loads ----
  for (std::size_t i = 0; i < c.count("structure.load"); ++i)
    s.loads.push_back(read_load(c, "structure.load[" + std::to_string(i) + "]", dim));
  if (c.has("structure.preload")) {
    s.has_preload = true;
    s.preload = read_load(c, "structure.preload", dim);
  }
  const std::vector<double> g_default{0, 0, -9.8};
  s.gravity = read_plane_vector(c, dim, "gravity", PlaneVector::direction, &g_default);

  // ---- analysis and time integration ----
  s.analysis = c.get_string("structure.analysis", "dynamic");
  c.require(s.analysis == "dynamic" || s.analysis == "static", "structure.analysis",
            "expected \"dynamic\" or \"static\"");
  s.load_steps = int(c.get_int("structure.load_steps", 10));
  c.require(s.load_steps >= 1, "structure.load_steps", "must be >= 1");
  s.integrator = c.get_string("structure.integrator", "central_difference");
  const auto ints = time_integrator_names();
  c.require(std::find(ints.begin(), ints.end(), s.integrator) != ints.end(), "structure.integrator",
            "unknown integrator (known: " + join(ints) + ")");
  s.time_step_safety = c.get_positive("structure.time_step_safety", 0.9);
  c.require(s.time_step_safety <= 1.0, "structure.time_step_safety",
            "must be <= 1 (a fraction of the stability limit)");
  s.rayleigh_alpha = c.get_double("structure.rayleigh_alpha", 0.0);
  c.require(s.rayleigh_alpha >= 0, "structure.rayleigh_alpha", "must be >= 0");
  s.rayleigh_beta = c.get_double("structure.rayleigh_beta", 0.0);
  c.require(s.rayleigh_beta >= 0, "structure.rayleigh_beta", "must be >= 0");
  s.end_time = s.analysis == "dynamic" ? c.get_positive("end_time") : c.get_double("end_time", 0);

  // ---- output ----
  // One [output] serves both programs of a coupled case: without keys of its own the structure
  // follows the fluid's output.frame_interval / output.log_interval (fluid_mps/README.md), so
  // that both write frames at the same times (and the fluid, which rejects keys it does not
  // know, needs no structure-only keys).
  const std::string fk = c.has("output.interval") ? "output.interval" : "output.frame_interval";
  // Without the key, a coupled case takes the fluid's default (end_time / 20) as well.
  s.frame_interval = c.get_double(fk, c.has("fluid") ? s.end_time / 20 : 0.0);
  c.require(s.frame_interval >= 0, fk, "must be >= 0");
  const std::string tk =
      c.has("output.timeseries_interval") ? "output.timeseries_interval" : "output.log_interval";
  s.timeseries_interval = c.get_double(tk, 0.0);
  c.require(s.timeseries_interval >= 0, tk, "must be >= 0");
  for (std::size_t i = 0; i < c.count("structure.watch"); ++i) {
    const std::string p = "structure.watch[" + std::to_string(i) + "]";
    WatchPoint w;
    w.name = c.get_string(p + ".name");
    c.require(!w.name.empty() && w.name.find_first_of(" ,\"") == std::string::npos, p + ".name",
              "expected a name without spaces or commas (it becomes CSV column names)");
    for (const auto& o : s.watch) c.require(o.name != w.name, p + ".name", "duplicate name");
    w.point = read_plane_vector(c, dim, p + ".point", PlaneVector::point);
    s.watch.push_back(w);
  }
  return s;
}

}  // namespace fsi::fem
