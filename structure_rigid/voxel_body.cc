#include "voxel_body.hpp"

#include <cmath>
#include <deque>
#include <limits>

#include "fsi/error.hpp"

namespace fsi::rigid {

double VoxelBody::volume() const {
  double v = 0;
  for (double x : volumes) v += x;
  return v;
}

Eigen::Vector3d VoxelBody::centroid() const {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < voxels.size(); ++k) s += volumes[k] * voxels[k];
  return s / volume();
}

double VoxelBody::lowest_z() const {
  double z = std::numeric_limits<double>::infinity();
  for (std::size_t i = 2; i < nodes.size(); i += 3) z = std::min(z, nodes[i]);
  return z;
}

VoxelBody voxelise(const std::vector<std::unique_ptr<Shape>>& shapes, double h, double shell_depth,
                   int dimension) {
  if (shapes.empty()) throw InputError("structure: no [[structure.shape]] to voxelise");
  const bool plane = dimension == 2;
  Eigen::Vector3d lo = shapes[0]->lower(), hi = shapes[0]->upper();
  for (const auto& s : shapes) lo = lo.cwiseMin(s->lower()), hi = hi.cwiseMax(s->upper());
  long n[3];
  for (int d = 0; d < 3; ++d)
    n[d] = std::max(1L, static_cast<long>(std::ceil((hi[d] - lo[d]) / h - 1e-9)));
  // A plane scene: one layer of cells whose centres lie on y = 0, nodes on y = 0 as well.
  if (plane) n[1] = 1, lo[1] = 0;
  const double cells = double(n[0]) * double(n[1]) * double(n[2]);
  if (cells > 2e8)
    throw InputError("structure.cell_size = " + std::to_string(h) + " gives " +
                     std::to_string(cells) + " grid cells: too fine for this body");
  // Padded grid (one empty layer around) so that the surface search needs no bounds checks; a
  // plane one is not padded along y (there is no outside there).
  const long ypad = plane ? 0 : 1;
  const long px = n[0] + 2, py = n[1] + 2 * ypad, pz = n[2] + 2;
  auto id = [&](long i, long j, long k) { return (k * py + j) * px + i; };
  std::vector<int> depth(static_cast<std::size_t>(px * py * pz), -1);  // -1 empty, else layer
  VoxelBody b;
  b.h = h;
  // Cell centre of padded index (i, j, k); a plane cell's centre lies on y = 0.
  auto centre = [&](long i, long j, long k) -> Eigen::Vector3d {
    return lo + h * Eigen::Vector3d(i - 0.5, plane ? 0.0 : j - 0.5, k - 0.5);
  };
  for (long k = 1; k <= n[2]; ++k)
    for (long j = ypad; j < n[1] + ypad; ++j)
      for (long i = 1; i <= n[0]; ++i) {
        const Eigen::Vector3d c = centre(i, j, k);
        for (const auto& s : shapes)
          if (s->contains(c)) {
            depth[id(i, j, k)] = std::numeric_limits<int>::max();
            break;
          }
      }
  // Breadth-first search from the empty voxels over 26 neighbours (2D: 8): depth = Chebyshev
  // layer.
  std::deque<long> queue;
  for (long k = 0; k < pz; ++k)
    for (long j = 0; j < py; ++j)
      for (long i = 0; i < px; ++i)
        if (depth[id(i, j, k)] < 0) queue.push_back(id(i, j, k));
  std::vector<int> dist(depth.size(), -1);
  for (long q : queue) dist[q] = 0;
  while (!queue.empty()) {
    const long q = queue.front();
    queue.pop_front();
    const long i = q % px, j = (q / px) % py, k = q / (px * py);
    for (long dk = -1; dk <= 1; ++dk)
      for (long dj = -ypad; dj <= ypad; ++dj)
        for (long di = -1; di <= 1; ++di) {
          const long a = i + di, bj = j + dj, c = k + dk;
          if (a < 0 || bj < 0 || c < 0 || a >= px || bj >= py || c >= pz) continue;
          const long r = id(a, bj, c);
          if (dist[r] < 0) dist[r] = dist[q] + 1, queue.push_back(r);
        }
  }
  const int layers = shell_depth > 0
                         ? std::max(1, static_cast<int>(std::ceil(shell_depth / h - 1e-9)))
                         : std::numeric_limits<int>::max();
  const long ny_nodes = plane ? 1 : n[1] + 1;
  std::vector<std::int64_t> node_id(static_cast<std::size_t>((n[0] + 1) * ny_nodes * (n[2] + 1)),
                                    -1);
  auto node = [&](long i, long j, long k) -> std::uint32_t {
    const long key = (k * ny_nodes + j) * (n[0] + 1) + i;
    if (node_id[key] < 0) {
      node_id[key] = b.layout.node_count++;
      for (int d = 0; d < 3; ++d)
        b.nodes.push_back(lo[d] + h * static_cast<double>(d == 0 ? i : d == 1 ? j : k));
    }
    return static_cast<std::uint32_t>(node_id[key]);
  };
  b.layout.dimension = plane ? 2 : 3;
  // Grid corners of a voxel, VTK hexahedron order: bottom face counter-clockwise seen from +z,
  // then the top face above it; a plane cell's four (VTK_QUAD): (x, z) = (0,0), (1,0), (1,1),
  // (0,1), counter-clockwise seen from -y.
  const long hex_corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                 {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const long quad_corner[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  for (long k = 1; k <= n[2]; ++k)
    for (long j = ypad; j < n[1] + ypad; ++j)
      for (long i = 1; i <= n[0]; ++i) {
        if (depth[id(i, j, k)] < 0) continue;
        b.voxels.push_back(centre(i, j, k));
        b.volumes.push_back(plane ? h * h : h * h * h);
        if (dist[id(i, j, k)] > layers) continue;
        b.interface_voxel.push_back(static_cast<std::uint32_t>(b.voxels.size() - 1));
        // Grid indices of the voxel's lowest corner (padded index minus the padding).
        const long g = i - 1, gj = j - ypad, gk = k - 1;
        if (plane)
          for (const auto& o : quad_corner)
            b.layout.cells.push_back(node(g + o[0], gj + o[1], gk + o[2]));
        else
          for (const auto& o : hex_corner)
            b.layout.cells.push_back(node(g + o[0], gj + o[1], gk + o[2]));
      }
  if (b.voxels.empty())
    throw InputError("structure: no voxel centre of edge " + std::to_string(h) +
                     " m lies inside the shapes (structure.cell_size too large?)");
  return b;
}

}  // namespace fsi::rigid
