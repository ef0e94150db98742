#include "fitted_mesh.hpp"

#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "fsi/error.hpp"

namespace fsi::rigid {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Signed volume and volume centroid of a hexahedron (VTK order) from 6 tetrahedra about its 0-6
// diagonal, the decomposition HexBody::volume uses on the fluid's side.
std::pair<double, Eigen::Vector3d> hex_volume(const std::array<Eigen::Vector3d, 8>& p) {
  static const int tets[6][2] = {{1, 2}, {2, 3}, {3, 7}, {7, 4}, {4, 5}, {5, 1}};
  double vol = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& t : tets) {
    const double v = (p[t[0]] - p[0]).dot((p[t[1]] - p[0]).cross(p[6] - p[0])) / 6;
    vol += v;
    m += v * (p[0] + p[t[0]] + p[t[1]] + p[6]) / 4;
  }
  return {vol, vol != 0 ? Eigen::Vector3d(m / vol) : m};
}

}  // namespace

VoxelBody fitted_cylinder(const Cylinder& c, double h) {
  const double R = c.radius(), s = 0.5 * R;  // the central square's half-width
  // n cells along each side of the square and along each quarter of the circle (arc pi R / 2),
  // m radial layers between the square's edge and the circle, nl layers along the axis.
  const int n = std::max(2, static_cast<int>(std::lround(kPi * R / (2 * h))));
  const int m = std::max(1, static_cast<int>(std::lround((R - s) / h)));
  const int nl = std::max(1, static_cast<int>(std::lround(c.length() / h)));
  if (double(n) * n * nl > 5e6)
    throw InputError("structure.cell_size = " + std::to_string(h) +
                     " gives a fitted cylinder mesh of more than 5e6 cells: too fine");

  // ---- the cross-section: 2-D nodes (deduplicated where blocks meet) and quads ----
  std::vector<std::array<double, 2>> q2;
  std::map<std::pair<long long, long long>, std::uint32_t> index;
  auto node2 = [&](double u, double w) {
    const auto key = std::make_pair(std::llround(u / R * 1e9), std::llround(w / R * 1e9));
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(q2.size());
    q2.push_back({u, w});
    index.emplace(key, id);
    return id;
  };
  std::vector<std::array<std::uint32_t, 4>> quads;
  std::vector<std::vector<std::uint32_t>> sq(n + 1, std::vector<std::uint32_t>(n + 1));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) sq[i][j] = node2(-s + 2 * s * i / n, -s + 2 * s * j / n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      quads.push_back({sq[i][j], sq[i + 1][j], sq[i + 1][j + 1], sq[i][j + 1]});
  for (int b = 0; b < 4; ++b) {
    // Block b: the +u side rotated by b quarter turns. Node (j, k): from the square's edge
    // point (s, s t_j) to the circle point at angle (pi / 4) t_j, t_j in [-1, 1], layer k of m.
    const double cb = std::cos(b * kPi / 2), sb = std::sin(b * kPi / 2);
    std::vector<std::vector<std::uint32_t>> id(n + 1, std::vector<std::uint32_t>(m + 1));
    for (int j = 0; j <= n; ++j) {
      const double t = -1.0 + 2.0 * j / n;
      const double iu = s, iw = s * t;
      const double ou = R * std::cos(kPi / 4 * t), ow = R * std::sin(kPi / 4 * t);
      for (int k = 0; k <= m; ++k) {
        const double f = double(k) / m;
        const double u = iu + f * (ou - iu), w = iw + f * (ow - iw);
        id[j][k] = node2(cb * u - sb * w, sb * u + cb * w);
      }
    }
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < m; ++k)
        quads.push_back({id[j][k], id[j][k + 1], id[j + 1][k + 1], id[j + 1][k]});
  }

  // ---- extrusion along the axis ----
  const int a = c.axis(), e1 = (a + 1) % 3, e2 = (a + 2) % 3;
  VoxelBody body;
  body.h = h;
  const std::size_t per_layer = q2.size();
  for (int l = 0; l <= nl; ++l)
    for (const auto& p : q2) {
      Eigen::Vector3d x = c.center();
      x[e1] += p[0], x[e2] += p[1];
      x[a] += -0.5 * c.length() + c.length() * l / nl;
      for (int d = 0; d < 3; ++d) body.nodes.push_back(x[d]);
    }
  body.layout.node_count = static_cast<std::uint32_t>(body.nodes.size() / 3);
  auto X = [&](std::uint32_t id) {
    return Eigen::Vector3d(body.nodes[3 * id], body.nodes[3 * id + 1], body.nodes[3 * id + 2]);
  };
  for (int l = 0; l < nl; ++l)
    for (const auto& q : quads) {
      std::array<std::uint32_t, 8> hex;
      for (int v = 0; v < 4; ++v) {
        hex[v] = static_cast<std::uint32_t>(l * per_layer + q[v]);
        hex[v + 4] = static_cast<std::uint32_t>((l + 1) * per_layer + q[v]);
      }
      std::array<Eigen::Vector3d, 8> p;
      for (int v = 0; v < 8; ++v) p[v] = X(hex[v]);
      auto [vol, centroid] = hex_volume(p);
      if (vol < 0) {  // the quad runs clockwise seen along the axis: flip to the VTK order
        std::swap(hex[1], hex[3]), std::swap(hex[5], hex[7]);
        for (int v = 0; v < 8; ++v) p[v] = X(hex[v]);
        std::tie(vol, centroid) = hex_volume(p);
      }
      if (!(vol > 0)) throw RunError("fitted cylinder mesh: degenerate cell (internal error)");
      body.interface_voxel.push_back(static_cast<std::uint32_t>(body.voxels.size()));
      body.voxels.push_back(centroid);
      body.volumes.push_back(vol);
      body.layout.cells.insert(body.layout.cells.end(), hex.begin(), hex.end());
    }
  return body;
}

}  // namespace fsi::rigid
