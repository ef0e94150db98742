#include "mps/hex_body.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mps {

namespace {
double tet_volume(const double* a, const double* b, const double* c, const double* d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
          u[2] * (v[0] * w[1] - v[1] * w[0])) /
         6.0;
}
}  // namespace

HexBody::HexBody(std::vector<double> nodes, std::vector<std::uint32_t> hexes,
                 std::vector<double> normals)
    : x_(std::move(nodes)),
      v_(x_.size(), 0.0),
      a_(x_.size(), 0.0),
      hex_(std::move(hexes)),
      normals_(std::move(normals)) {
  if (!normals_.empty() && normals_.size() != hex_.size() / 8 * 3)
    throw std::invalid_argument("cell normals are not M x 3");
  if (x_.size() % 3 != 0) throw std::invalid_argument("node positions are not N x 3");
  if (hex_.size() % 8 != 0) throw std::invalid_argument("cell list is not M x 8 node ids");
  for (auto id : hex_)
    if (id >= this->nodes())
      throw std::invalid_argument("cell node id " + std::to_string(id) + " >= node count " +
                                  std::to_string(this->nodes()));
  for (std::size_t h = 0; h < cells(); ++h)
    if (!(volume(h) > 0.0))
      throw std::invalid_argument("hexahedron " + std::to_string(h) +
                                  " is inverted or degenerate (check the VTK node order)");
}

void HexBody::set_state(const std::vector<double>& x, const std::vector<double>& v,
                        const std::vector<double>& a) {
  if (x.size() != x_.size() || v.size() != x_.size() || (!a.empty() && a.size() != x_.size()))
    throw std::invalid_argument("body state has " + std::to_string(x.size() / 3) +
                                " nodes, expected " + std::to_string(this->nodes()));
  x_ = x;
  v_ = v;
  if (a.empty())
    std::fill(a_.begin(), a_.end(), 0.0);
  else
    a_ = a;
}

void HexBody::fill_accelerations(std::vector<double>& acc, std::size_t first) const {
  for (std::size_t h = 0; h < cells(); ++h)
    for (int a = 0; a < 3; ++a) {
      double s = 0.0;
      for (int q = 0; q < 8; ++q) s += 0.125 * a_[3 * hex_[8 * h + q] + a];
      acc[3 * (first + h) + a] = s;
    }
}

double HexBody::volume(std::size_t h) const {
  const std::uint32_t* c = &hex_[8 * h];
  auto P = [&](int q) { return &x_[3 * c[q]]; };
  static const int tets[6][2] = {{1, 2}, {2, 3}, {3, 7}, {7, 4}, {4, 5}, {5, 1}};
  double vol = 0.0;
  for (const auto& t : tets) vol += tet_volume(P(0), P(t[0]), P(t[1]), P(6));
  return vol;
}

void HexBody::fill_cells(GhostCells& cells, std::size_t first, std::int32_t wall) const {
  for (std::size_t h = 0; h < this->cells(); ++h) {
    double cx[3] = {0, 0, 0}, cv[3] = {0, 0, 0};
    for (int q = 0; q < 8; ++q) {
      const std::uint32_t id = hex_[8 * h + q];
      for (int a = 0; a < 3; ++a) {
        cx[a] += 0.125 * x_[3 * id + a];
        cv[a] += 0.125 * v_[3 * id + a];
      }
    }
    const std::size_t c = first + h;
    const double vol = volume(h);
    if (!(vol > 0.0))
      throw std::invalid_argument("hexahedron " + std::to_string(h) + " became inverted");
    cells.x[c] = cx[0], cells.y[c] = cx[1], cells.z[c] = cx[2];
    cells.vx[c] = cv[0], cells.vy[c] = cv[1], cells.vz[c] = cv[2];
    cells.volume[c] = vol;
    cells.l[c] = cells.dim.size_of(vol);
    cells.wall[c] = wall;
    const bool has = !normals_.empty();
    cells.nx[c] = has ? normals_[3 * h] : 0.0;
    cells.ny[c] = has ? normals_[3 * h + 1] : 0.0;
    cells.nz[c] = has ? normals_[3 * h + 2] : 0.0;
  }
}

void HexBody::node_forces(const double* cell_force, std::vector<double>& out) const {
  out.assign(x_.size(), 0.0);
  for (std::size_t h = 0; h < cells(); ++h)
    for (int q = 0; q < 8; ++q)
      for (int a = 0; a < 3; ++a) out[3 * hex_[8 * h + q] + a] += 0.125 * cell_force[3 * h + a];
}

void box_hexahedra(const std::array<double, 3>& lo, const std::array<double, 3>& size,
                   const std::array<int, 3>& n, std::vector<double>& nodes,
                   std::vector<std::uint32_t>& hexes) {
  nodes.clear();
  hexes.clear();
  auto id = [&](int i, int j, int k) {
    return static_cast<std::uint32_t>((k * (n[1] + 1) + j) * (n[0] + 1) + i);
  };
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i) {
        nodes.push_back(lo[0] + size[0] * i / n[0]);
        nodes.push_back(lo[1] + size[1] * j / n[1]);
        nodes.push_back(lo[2] + size[2] * k / n[2]);
      }
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        for (auto v :
             {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)})
          hexes.push_back(v);
}

}  // namespace mps
