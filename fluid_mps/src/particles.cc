#include "mps/particles.hpp"

namespace mps {

namespace {
template <class T>
void apply(std::vector<T>& a, const std::vector<std::int32_t>& perm, std::vector<T>& tmp) {
  tmp.resize(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) tmp[k] = a[perm[k]];
  a.swap(tmp);
}
}  // namespace

void Particles::permute(const std::vector<std::int32_t>& perm) {
  std::vector<double> td;
  for (auto* a : {&x, &y, &z, &vx, &vy, &vz, &p, &n, &rho, &l}) apply(*a, perm, td);
  std::vector<std::int32_t> ti;
  apply(level, perm, ti);
  apply(home, perm, ti);
  std::vector<std::uint8_t> tu;
  apply(surface, perm, tu);
  std::vector<std::int64_t> tl;
  apply(id, perm, tl);
}

}  // namespace mps
