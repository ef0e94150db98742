#include "mps/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mps {

namespace {
std::string fmt(const Vec3& v) {
  std::ostringstream s;
  s << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
  return s.str();
}
// Fills [lo, lo + size] with n_a = round(size_a / cell) cells per axis; normal(p) gives each
// cell's wetted-surface normal. 2D: one layer at y = 0, each cell's volume its area.
template <class N>
void fill_box(const Vec3& lo, const Vec3& size, double cell, std::int32_t wall_id, GhostCells& out,
              Dimension dim, N&& normal) {
  int n[3];
  double h[3];
  for (int a = 0; a < 3; ++a) {
    n[a] = std::max(1, static_cast<int>(std::lround(size[a] / cell)));
    h[a] = size[a] / n[a];
  }
  if (dim.plane()) n[1] = 1;
  const double vol = dim.plane() ? h[0] * h[2] : h[0] * h[1] * h[2];
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Vec3 p{lo[0] + (i + 0.5) * h[0], dim.plane() ? 0.0 : lo[1] + (j + 0.5) * h[1],
                     lo[2] + (k + 0.5) * h[2]};
        const Vec3 n = normal(p);
        out.add(p[0], p[1], p[2], vol, wall_id, n[0], n[1], n[2]);
      }
}

// Strict interior overlap of two boxes (touching faces do not count); 2D: in the x-z plane.
bool boxes_overlap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi,
                   Dimension dim) {
  const double eps = 1e-9;
  for (int a = 0; a < 3; ++a) {
    if (a == 1 && dim.plane()) continue;
    if (ahi[a] <= blo[a] + eps || bhi[a] <= alo[a] + eps) return false;
  }
  return true;
}
}  // namespace

Vec3 box_face_normal(const Vec3& lo, const Vec3& hi, const Vec3& p, Dimension dim) {
  double best = 1e300;
  Vec3 n{0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (a == 1 && dim.plane()) continue;  // 2D: no y faces
    if (p[a] - lo[a] < best) best = p[a] - lo[a], n = {0, 0, 0}, n[a] = -1;
    if (hi[a] - p[a] < best) best = hi[a] - p[a], n = {0, 0, 0}, n[a] = 1;
  }
  return n;
}

void BoxShape::voxelise(double cell, std::int32_t wall_id, GhostCells& out) const {
  const Vec3 hi{lo_[0] + size_[0], lo_[1] + size_[1], lo_[2] + size_[2]};
  fill_box(lo_, size_, cell, wall_id, out, dim_,
           [&](const Vec3& p) { return box_face_normal(lo_, hi, p, dim_); });
}
bool BoxShape::overlaps_cube(const Vec3& p, double half) const {
  const Vec3 clo{p[0] - half, p[1] - half, p[2] - half}, chi{p[0] + half, p[1] + half, p[2] + half};
  const Vec3 hi{lo_[0] + size_[0], lo_[1] + size_[1], lo_[2] + size_[2]};
  return boxes_overlap(clo, chi, lo_, hi, dim_);
}
std::string BoxShape::describe() const { return "box at " + fmt(lo_) + " of size " + fmt(size_); }

void TankShape::voxelise(double cell, std::int32_t wall_id, GhostCells& out) const {
  // The cells of the wall layers have edge lengths that divide the inner sizes exactly; the wall
  // thickness is rounded up to whole cells so the support k l of the nearest particles is covered.
  const int nt = std::max(1, static_cast<int>(std::ceil(t_ / cell - 1e-9)));
  const double t = nt * cell;
  const Vec3 hi{lo_[0] + size_[0], lo_[1] + size_[1], lo_[2] + size_[2]};
  // Normal: towards the nearest point of the water box (diagonal at edges and corners).
  auto normal = [&](const Vec3& p) {
    Vec3 d;
    double len2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double top = a == 2 ? 1e300 : hi[a];
      d[a] = std::min(std::max(p[a], lo_[a]), top) - p[a];
      len2 += d[a] * d[a];
    }
    const double len = std::sqrt(len2);
    return len > 0 ? Vec3{d[0] / len, d[1] / len, d[2] / len} : Vec3{0, 0, 0};
  };
  // Floor: under the inner box and under the side walls.
  fill_box({lo_[0] - t, lo_[1] - t, lo_[2] - t}, {size_[0] + 2 * t, size_[1] + 2 * t, t}, cell,
           wall_id, out, dim_, normal);
  // Side walls x-, x+ (full y extent including corners), then y-, y+ (between them; none in 2D).
  fill_box({lo_[0] - t, lo_[1] - t, lo_[2]}, {t, size_[1] + 2 * t, size_[2]}, cell, wall_id, out,
           dim_, normal);
  fill_box({hi[0], lo_[1] - t, lo_[2]}, {t, size_[1] + 2 * t, size_[2]}, cell, wall_id, out, dim_,
           normal);
  if (dim_.plane()) return;
  fill_box({lo_[0], lo_[1] - t, lo_[2]}, {size_[0], t, size_[2]}, cell, wall_id, out, dim_, normal);
  fill_box({lo_[0], hi[1], lo_[2]}, {size_[0], t, size_[2]}, cell, wall_id, out, dim_, normal);
}
bool TankShape::overlaps_cube(const Vec3& p, double half) const {
  // Inside the inner box (open to the top) means no overlap.
  const double eps = 1e-9;
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    if (a == 1 && dim_.plane()) continue;  // 2D: the x-z section
    if (p[a] - half < lo_[a] - eps) inside = false;
    if (a < 2 && p[a] + half > lo_[a] + size_[a] + eps) inside = false;
  }
  if (inside) return false;
  // Outside the inner box: overlapping when it touches the walls' outer extent below the rim.
  const Vec3 clo{p[0] - half, p[1] - half, p[2] - half}, chi{p[0] + half, p[1] + half, p[2] + half};
  const Vec3 olo{lo_[0] - t_, lo_[1] - t_, lo_[2] - t_};
  const Vec3 ohi{lo_[0] + size_[0] + t_, lo_[1] + size_[1] + t_, lo_[2] + size_[2]};
  return boxes_overlap(clo, chi, olo, ohi, dim_);
}
std::string TankShape::describe() const {
  return "tank with inner box at " + fmt(lo_) + " of size " + fmt(size_);
}

void CylinderShape::voxelise(double cell, std::int32_t wall_id, GhostCells& out) const {
  // 2D: the axis is y (the scene checks it), one slice at y = 0, each cell its area.
  const int a = axis_, b = (axis_ + 1) % 3, c = (axis_ + 2) % 3;
  const int nl = dim_.plane() ? 1 : std::max(1, static_cast<int>(std::lround(len_ / cell)));
  const double hl = len_ / nl;
  const int nr = static_cast<int>(std::ceil(r_ / cell)) + 1;
  const double vol = dim_.plane() ? cell * cell : hl * cell * cell;
  for (int q = 0; q < nl; ++q)
    for (int i = -nr; i < nr; ++i)
      for (int j = -nr; j < nr; ++j) {
        const double u = (i + 0.5) * cell, v = (j + 0.5) * cell;
        if (u * u + v * v > r_ * r_) continue;
        Vec3 p;
        p[a] = dim_.plane() ? 0.0 : base_[a] + (q + 0.5) * hl;
        p[b] = base_[b] + u;
        p[c] = base_[c] + v;
        // Normal of the nearest surface: the mantle (radial) or an end face (axial).
        Vec3 n{0, 0, 0};
        const double rr = std::sqrt(u * u + v * v), s0 = (q + 0.5) * hl, s1 = len_ - s0;
        if ((dim_.plane() || r_ - rr <= std::min(s0, s1)) && rr > 0) {
          n[b] = u / rr;
          n[c] = v / rr;
        } else {
          n[a] = s0 < s1 ? -1.0 : 1.0;
        }
        out.add(p[0], p[1], p[2], vol, wall_id, n[0], n[1], n[2]);
      }
}
bool CylinderShape::overlaps_cube(const Vec3& p, double half) const {
  const int a = axis_, b = (axis_ + 1) % 3, c = (axis_ + 2) % 3;
  const double s = p[a] - base_[a];
  if (!dim_.plane() && (s + half <= 1e-9 || s - half >= len_ - 1e-9)) return false;
  // Nearest point of the cube's cross-section square to the axis.
  auto nearest = [&](double d) { return std::max(0.0, std::fabs(d) - half); };
  const double du = nearest(p[b] - base_[b]), dv = nearest(p[c] - base_[c]);
  return du * du + dv * dv < r_ * r_ * (1 - 1e-9);
}
std::string CylinderShape::describe() const {
  std::ostringstream s;
  s << "cylinder at " << fmt(base_) << " of radius " << r_;
  return s.str();
}

}  // namespace mps
