#include "mps/ghost_cells.hpp"

#include <cmath>

namespace mps {

void GhostCells::clear() {
  for (auto* v : {&x, &y, &z, &l, &volume, &vx, &vy, &vz, &nx, &ny, &nz}) v->clear();
  wall.clear();
}

void GhostCells::reserve(std::size_t n) {
  for (auto* v : {&x, &y, &z, &l, &volume, &vx, &vy, &vz, &nx, &ny, &nz}) v->reserve(n);
  wall.reserve(n);
}

void GhostCells::truncate(std::size_t n) {
  for (auto* v : {&x, &y, &z, &l, &volume, &vx, &vy, &vz, &nx, &ny, &nz}) v->resize(n);
  wall.resize(n);
}

void GhostCells::add(double cx, double cy, double cz, double vol, std::int32_t wall_id, double nxc,
                     double nyc, double nzc) {
  nx.push_back(nxc);
  ny.push_back(nyc);
  nz.push_back(nzc);
  x.push_back(cx);
  y.push_back(cy);
  z.push_back(cz);
  volume.push_back(vol);
  l.push_back(dim.size_of(vol));
  vx.push_back(0.0);
  vy.push_back(0.0);
  vz.push_back(0.0);
  wall.push_back(wall_id);
}

void GhostCells::append(const GhostCells& o, std::int32_t wall_offset) {
  for (std::size_t c = 0; c < o.size(); ++c) {
    add(o.x[c], o.y[c], o.z[c], o.volume[c], o.wall[c] + wall_offset, o.nx[c], o.ny[c], o.nz[c]);
    vx.back() = o.vx[c];
    vy.back() = o.vy[c];
    vz.back() = o.vz[c];
  }
}

}  // namespace mps
