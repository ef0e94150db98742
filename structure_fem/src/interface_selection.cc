#include "structure_fem/interface_selection.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "fsi/error.hpp"

namespace fsi::fem {

namespace {

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 node(const FeMesh& m, std::uint32_t n) { return {{m.X[3 * n], m.X[3 * n + 1], m.X[3 * n + 2]}}; }

void check_ids(const FeMesh& mesh, const FaceSet& faces) {
  std::set<int> present;
  for (const auto& f : mesh.boundary_faces) present.insert(f.boundary_id);
  for (int id : faces.ids)
    if (!present.count(id)) {
      std::string list;
      for (int p : present) list += (list.empty() ? "" : " ") + std::to_string(p);
      throw InputError(faces.key + ": boundary id " + std::to_string(id) +
                       " is not on the mesh surface (present: " + list +
                       "; box faces x-, x+, y-, y+, z-, z+ are 0..5)");
    }
}

bool in(const FaceSet& fs, int id) {
  return std::find(fs.ids.begin(), fs.ids.end(), id) != fs.ids.end();
}

}  // namespace

std::vector<char> fixed_dofs(const FeMesh& mesh, const FaceSet& faces) {
  check_ids(mesh, faces);
  std::vector<char> fixed(3 * mesh.n_nodes, 0);
  // Plane strain: u_y = 0 everywhere (fe_mesh.hpp), so the y dofs never move.
  if (mesh.dim == 2)
    for (std::size_t n = 0; n < mesh.n_nodes; ++n) fixed[3 * n + 1] = 1;
  for (const auto& f : mesh.boundary_faces)
    if (in(faces, f.boundary_id))
      for (auto n : f.nodes) fixed[3 * n] = fixed[3 * n + 1] = fixed[3 * n + 2] = 1;
  return fixed;
}

void add_face_load(const FeMesh& mesh, const FaceLoad& load, std::vector<double>& f) {
  check_ids(mesh, load.faces);
  double area = 0;
  for (const auto& bf : mesh.boundary_faces)
    if (in(load.faces, bf.boundary_id))
      for (double w : bf.weights) area += w;
  for (const auto& bf : mesh.boundary_faces) {
    if (!in(load.faces, bf.boundary_id)) continue;
    for (std::size_t k = 0; k < bf.nodes.size(); ++k)
      for (int d = 0; d < 3; ++d) f[3 * bf.nodes[k] + d] += load.force[d] * bf.weights[k] / area;
  }
}

double point_triangle_distance(const V3& p, const V3& a, const V3& b, const V3& c) {
  // Closest point on a triangle by Voronoi regions (Ericson, Real-Time Collision Detection 5.1.5).
  const V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto dist = [&](const V3& q) {
    const V3 d = sub(p, q);
    return std::sqrt(dot(d, d));
  };
  if (d1 <= 0 && d2 <= 0) return dist(a);
  const V3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dist(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return dist({{a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]}});
  }
  const V3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dist(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return dist({{a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]}});
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return dist({{b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])}});
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return dist(
      {{a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w}});
}

InterfaceLayout select_interface(const FeMesh& mesh, const FaceSet& wetted, double depth) {
  InterfaceLayout lay;
  if (wetted.ids.empty()) return lay;
  check_ids(mesh, wetted);
  struct Tri {
    V3 a, b, c, lo, hi;
  };
  std::vector<Tri> tris;
  for (const auto& f : mesh.boundary_faces) {
    if (!in(wetted, f.boundary_id)) continue;
    if (f.n_corners == 2) {
      // 2D: the wetted edge is a segment, a triangle whose third corner is its second.
      const V3 a = node(mesh, f.corners[0]), b = node(mesh, f.corners[1]);
      Tri tr{a, b, b, {}, {}};
      for (int d = 0; d < 3; ++d) {
        tr.lo[d] = std::min(a[d], b[d]);
        tr.hi[d] = std::max(a[d], b[d]);
      }
      tris.push_back(tr);
      continue;
    }
    const V3 p[4] = {node(mesh, f.corners[0]), node(mesh, f.corners[1]), node(mesh, f.corners[2]),
                     node(mesh, f.corners[3])};
    for (const auto& t : {std::array<int, 3>{{0, 1, 2}}, std::array<int, 3>{{0, 2, 3}}}) {
      Tri tr{p[t[0]], p[t[1]], p[t[2]], {}, {}};
      for (int d = 0; d < 3; ++d) {
        tr.lo[d] = std::min({tr.a[d], tr.b[d], tr.c[d]});
        tr.hi[d] = std::max({tr.a[d], tr.b[d], tr.c[d]});
      }
      tris.push_back(tr);
    }
  }
  // Corners within the depth of the wetted surface (with a round-off allowance).
  const double tol = depth + 1e-9 * std::max(mesh.min_vertex_distance, 1e-12);
  std::vector<signed char> near(mesh.n_nodes, -1);  // -1 unknown, 0 no, 1 yes
  auto is_near = [&](std::uint32_t n) {
    if (near[n] >= 0) return near[n] == 1;
    const V3 p = node(mesh, n);
    bool hit = false;
    for (const auto& t : tris) {
      bool out = false;
      for (int d = 0; d < 3 && !out; ++d) out = p[d] < t.lo[d] - tol || p[d] > t.hi[d] + tol;
      if (out) continue;
      if (point_triangle_distance(p, t.a, t.b, t.c) <= tol) {
        hit = true;
        break;
      }
    }
    near[n] = hit;
    return hit;
  };
  std::vector<long> local(mesh.n_nodes, -1);
  const int nc = mesh.corners_per_cell();
  for (std::size_t c = 0; c < mesh.n_cells; ++c) {
    const std::uint32_t* corners = &mesh.cell_corners[nc * c];
    bool take = false;
    for (int k = 0; k < nc && !take; ++k) take = is_near(corners[k]);
    if (!take) continue;
    lay.fe_cells.push_back(std::uint32_t(c));
    for (int k = 0; k < nc; ++k) {
      if (local[corners[k]] < 0) {
        local[corners[k]] = long(lay.nodes.size());
        lay.nodes.push_back(corners[k]);
      }
      lay.cells.push_back(std::uint32_t(local[corners[k]]));
    }
  }
  return lay;
}

}  // namespace fsi::fem
