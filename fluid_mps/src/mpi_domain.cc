#include "mps/mpi_domain.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "fsi/error.hpp"
#include "mps/solver.hpp"

namespace mps {

namespace {

// A particle on the wire: every array of Particles, as doubles (ids below 2^53 are exact).
constexpr int kRecord = 14;

void pack(const Particles& p, std::size_t i, std::vector<double>& out) {
  const double r[kRecord] = {p.x[i],
                             p.y[i],
                             p.z[i],
                             p.vx[i],
                             p.vy[i],
                             p.vz[i],
                             p.p[i],
                             p.n[i],
                             p.rho[i],
                             p.l[i],
                             double(p.level[i]),
                             double(p.home[i]),
                             double(p.surface[i]),
                             double(p.id[i])};
  out.insert(out.end(), r, r + kRecord);
}

void append(Particles& p, const double* r) {
  p.add(r[0], r[1], r[2], r[9]);
  const std::size_t i = p.size() - 1;
  p.vx[i] = r[3], p.vy[i] = r[4], p.vz[i] = r[5], p.p[i] = r[6], p.n[i] = r[7], p.rho[i] = r[8];
  p.level[i] = static_cast<std::int32_t>(r[10]);
  p.home[i] = static_cast<std::int32_t>(r[11]);
  p.surface[i] = static_cast<std::uint8_t>(r[12]);
  p.id[i] = static_cast<std::int64_t>(r[13]);
}

// Sends out[r] to rank r; returns what every rank sent here, in rank order, with counts[r]
// doubles from rank r.
std::vector<double> all_to_all(MPI_Comm comm, const std::vector<std::vector<double>>& out,
                               std::vector<int>& counts) {
  const int n = static_cast<int>(out.size());
  std::vector<int> sc(n), sd(n), rd(n);
  counts.assign(n, 0);
  for (int r = 0; r < n; ++r) sc[r] = static_cast<int>(out[r].size());
  MPI_Alltoall(sc.data(), 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  std::vector<double> send;
  for (int r = 0; r < n; ++r) {
    sd[r] = static_cast<int>(send.size());
    send.insert(send.end(), out[r].begin(), out[r].end());
  }
  int total = 0;
  for (int r = 0; r < n; ++r) rd[r] = total, total += counts[r];
  std::vector<double> recv(total);
  MPI_Alltoallv(send.data(), sc.data(), sd.data(), MPI_DOUBLE, recv.data(), counts.data(),
                rd.data(), MPI_DOUBLE, comm);
  return recv;
}

// Every rank's `out`, concatenated in rank order, on rank 0 (empty elsewhere).
std::vector<double> gather_to_first(MPI_Comm comm, const std::vector<double>& out) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int n = static_cast<int>(out.size());
  std::vector<int> counts(rank == 0 ? size : 0), displ(rank == 0 ? size : 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<double> all;
  if (rank == 0) {
    int total = 0;
    for (int r = 0; r < size; ++r) displ[r] = total, total += counts[r];
    all.resize(total);
  }
  MPI_Gatherv(out.data(), n, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, 0,
              comm);
  return all;
}

}  // namespace

MpiDomain::MpiDomain(MPI_Comm comm, Solver& s, MpiDomainOptions opt) : opt_(opt) {
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  const auto& prm = s.params();
  const auto& sp = s.spacings();
  const double l_min = sp.front(), l_max = sp.back();
  margin_ = opt_.margin * l_min;
  // Every pair a pass reads lies within k max(l_i, l_j) <= k l_max (the virtual points of a
  // coarse neighbour, Eq. 14-15, are computed from its own position).
  halo_width_ = prm.radius_factor * l_max + margin_;
  const Particles& p = s.particles();
  // Each rank starts owning every size-th row, so that the first distribution is an ordinary
  // migration (and its cost histogram an ordinary reduction).
  std::vector<std::int32_t> mine;
  for (std::size_t i = rank_; i < p.size(); i += size_)
    mine.push_back(static_cast<std::int32_t>(i));
  s.particles().permute(mine);
  owned_ = mine.size();
  halo_ = 0;
  s.set_domain(this);
  distribute(s, true);
}

MpiDomain::~MpiDomain() { MPI_Comm_free(&comm_); }

double MpiDomain::coordinate(const Particles& p, std::size_t i) const {
  return axis_ == 0 ? p.x[i] : axis_ == 1 ? p.y[i] : p.z[i];
}

int MpiDomain::slab_of(double c) const {
  return static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), c) - cuts_.begin());
}

void MpiDomain::draw_cuts(const Particles& p, const std::vector<double>& cost) {
  // The slabs run along the longest side of the water's box now (a dam break's column is tall,
  // its surge long), cut at the cost quantiles along it from a histogram reduced over the
  // ranks (bins of a quarter of the finest spacing at most): every rank draws the same cuts.
  double ext[6] = {1e300, 1e300, 1e300, 1e300, 1e300, 1e300};  // -lo, hi per axis, as minima
  for (std::size_t i = 0; i < owned_; ++i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a)
      ext[a] = std::min(ext[a], c[a]), ext[3 + a] = std::min(ext[3 + a], -c[a]);
  }
  MPI_Allreduce(MPI_IN_PLACE, ext, 6, MPI_DOUBLE, MPI_MIN, comm_);
  axis_ = 0;
  for (int a = 1; a < 3; ++a)
    if (-ext[3 + a] - ext[a] > -ext[3 + axis_] - ext[axis_]) axis_ = a;
  double lo = ext[axis_], hi = -ext[3 + axis_];
  cuts_.assign(size_ - 1, lo);
  if (!(hi > lo)) return;
  const double span = hi - lo;
  const std::size_t nb = static_cast<std::size_t>(
      std::clamp(std::ceil(span / (0.25 * margin_ / opt_.margin)), 16.0, 65536.0));
  std::vector<double> h(nb, 0.0);
  for (std::size_t i = 0; i < owned_; ++i) {
    const auto b = std::min<std::size_t>(
        nb - 1, static_cast<std::size_t>((coordinate(p, i) - lo) / span * double(nb)));
    h[b] += cost[i];
  }
  MPI_Allreduce(MPI_IN_PLACE, h.data(), static_cast<int>(nb), MPI_DOUBLE, MPI_SUM, comm_);
  const double total = std::accumulate(h.begin(), h.end(), 0.0);
  double acc = 0.0;
  std::size_t b = 0;
  for (int r = 1; r < size_; ++r) {
    const double target = total * r / size_;
    while (b < nb && acc + h[b] < target) acc += h[b++];
    // Within bin b, linearly in its cost.
    const double f = (b < nb && h[b] > 0) ? (target - acc) / h[b] : 0.0;
    cuts_[r - 1] = lo + span * (double(b) + f) / double(nb);
  }
  ++rebalances_;
}

void MpiDomain::redistribute(Solver& s) {
  owned_ = s.particles().size();
  halo_ = 0;
  distribute(s, false);
}

void MpiDomain::distribute(Solver& s, bool first) {
  const double t0 = MPI_Wtime();
  Particles& p = s.particles();
  // Each owned particle's cost: its rows in the candidate lists of the last build (fluid and
  // wall pairs), or 1 before the first build.
  std::vector<double> cost(owned_, 1.0);
  const auto& ff = s.fluid_list();
  const auto& fw = s.wall_list();
  if (ff.start.size() == p.size() + 1 && fw.start.size() == p.size() + 1 &&
      ff.start.size() > owned_)
    for (std::size_t i = 0; i < owned_; ++i)
      cost[i] = 1.0 + double(ff.start[i + 1] - ff.start[i]) + double(fw.start[i + 1] - fw.start[i]);
  // Drop the halo: rows [0, owned_) are this rank's.
  {
    std::vector<std::int32_t> keep(owned_);
    std::iota(keep.begin(), keep.end(), 0);
    p.permute(keep);
  }
  // Rebalance when the cuts no longer share the cost.
  bool redraw = first;
  if (!first) {
    std::vector<double> per(size_, 0.0);
    for (std::size_t i = 0; i < owned_; ++i) per[slab_of(coordinate(p, i))] += cost[i];
    MPI_Allreduce(MPI_IN_PLACE, per.data(), size_, MPI_DOUBLE, MPI_SUM, comm_);
    const double mean = std::accumulate(per.begin(), per.end(), 0.0) / size_;
    redraw = *std::max_element(per.begin(), per.end()) > (1.0 + opt_.imbalance) * mean;
  }
  if (redraw) draw_cuts(p, cost);
  // Migration: the particles whose slab is another rank's go there.
  std::vector<std::vector<double>> out(size_);
  std::vector<std::int32_t> stay;
  for (std::size_t i = 0; i < owned_; ++i) {
    const int r = slab_of(coordinate(p, i));
    if (r == rank_)
      stay.push_back(static_cast<std::int32_t>(i));
    else
      pack(p, i, out[r]);
  }
  std::vector<int> counts;
  std::vector<double> in = all_to_all(comm_, out, counts);
  if (!first) migrated_ += static_cast<std::int64_t>(owned_ - stay.size());
  p.permute(stay);
  for (std::size_t k = 0; k < in.size(); k += kRecord) append(p, &in[k]);
  owned_ = p.size();
  // Owned rows in bucket order (the solver does not reorder with a domain): neighbours close in
  // memory, ties by id so that the order depends on the state alone.
  {
    const double cell = s.params().radius_factor * s.spacings().front();
    std::vector<std::int64_t> key(owned_);
    for (std::size_t i = 0; i < owned_; ++i) {
      const auto q = [&](double c) {
        return static_cast<std::int64_t>(std::floor(c / cell)) + (1 << 20);
      };
      key[i] = (q(p.x[i]) << 42) | (q(p.y[i]) << 21) | q(p.z[i]);
    }
    std::vector<std::int32_t> order(owned_);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
      return key[a] != key[b] ? key[a] < key[b] : p.id[a] < p.id[b];
    });
    p.permute(order);
  }
  // The halo: each owned particle within halo_width_ of another rank's slab is copied there.
  send_rows_.assign(size_, {});
  for (auto& o : out) o.clear();
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    const double lo = r == 0 ? -1e300 : cuts_[r - 1] - halo_width_;
    const double hi = r == size_ - 1 ? 1e300 : cuts_[r] + halo_width_;
    for (std::size_t i = 0; i < owned_; ++i) {
      const double c = coordinate(p, i);
      if (c >= lo && c <= hi) {
        send_rows_[r].push_back(static_cast<std::int32_t>(i));
        pack(p, i, out[r]);
      }
    }
  }
  in = all_to_all(comm_, out, counts);
  recv_count_.assign(size_, 0);
  recv_first_.assign(size_, 0);
  std::size_t row = owned_;
  for (int r = 0; r < size_; ++r) {
    recv_first_[r] = static_cast<int>(row);
    recv_count_[r] = counts[r] / kRecord;
    row += recv_count_[r];
  }
  for (std::size_t k = 0; k < in.size(); k += kRecord) append(p, &in[k]);
  halo_ = p.size() - owned_;
  x0_.assign(p.x.begin(), p.x.begin() + owned_);
  y0_.assign(p.y.begin(), p.y.begin() + owned_);
  z0_.assign(p.z.begin(), p.z.begin() + owned_);
  xp_ = x0_, yp_ = y0_, zp_ = z0_;
  last_step_ = 0.0;
  s.particles_replaced();
  ++distributions_;
  distribute_s_ += MPI_Wtime() - t0;
}

void MpiDomain::before_step(Solver& s) {
  // The largest displacement of any particle since the distribution, and over the last step.
  const Particles& p = s.particles();
  double d[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < owned_; ++i) {
    const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i], dz = p.z[i] - z0_[i];
    const double ex = p.x[i] - xp_[i], ey = p.y[i] - yp_[i], ez = p.z[i] - zp_[i];
    d[0] = std::max(d[0], dx * dx + dy * dy + dz * dz);
    d[1] = std::max(d[1], ex * ex + ey * ey + ez * ez);
    xp_[i] = p.x[i], yp_[i] = p.y[i], zp_[i] = p.z[i];
  }
  MPI_Allreduce(MPI_IN_PLACE, d, 2, MPI_DOUBLE, MPI_MAX, comm_);
  const double moved = std::sqrt(d[0]);
  last_step_ = std::sqrt(d[1]);
  // Two particles that approach each other each moved at most margin / 2: the halo held.
  // A larger move means a pass may have missed a pair: refuse to go on rather than be wrong.
  if (moved > 0.5 * margin_)
    throw fsi::RunError("fluid_mps (ranks): a particle moved " + std::to_string(moved) +
                        " m since the halo was built, more than its margin " +
                        std::to_string(0.5 * margin_) +
                        " m allows (a step far larger than "
                        "the last one)");
  // The next step moves no particle by more than twice the last step's largest move (x* and
  // x^{n+1}, with room for the velocity to grow): redistribute before it could break the bound.
  if (moved + 2.0 * last_step_ >= 0.5 * margin_) distribute(s, false);
}

void MpiDomain::refresh(Solver& s, HaloStage stage) {
  const double t0 = MPI_Wtime();
  const auto fields = s.halo_fields(stage);
  std::size_t row_bytes = 0;
  for (const auto& f : fields) row_bytes += f.bytes;
  std::vector<int> sc(size_), sd(size_), rc(size_), rd(size_);
  std::size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    sd[r] = static_cast<int>(total);
    sc[r] = static_cast<int>(send_rows_[r].size() * row_bytes);
    total += sc[r];
  }
  sbuf_.resize(total);
  char* w = sbuf_.data();
  for (int r = 0; r < size_; ++r)
    for (const auto i : send_rows_[r])
      for (const auto& f : fields) {
        std::memcpy(w, static_cast<const char*>(f.data) + f.bytes * i, f.bytes);
        w += f.bytes;
      }
  total = 0;
  for (int r = 0; r < size_; ++r) {
    rd[r] = static_cast<int>(total);
    rc[r] = static_cast<int>(recv_count_[r] * row_bytes);
    total += rc[r];
  }
  rbuf_.resize(total);
  MPI_Alltoallv(sbuf_.data(), sc.data(), sd.data(), MPI_BYTE, rbuf_.data(), rc.data(), rd.data(),
                MPI_BYTE, comm_);
  const char* q = rbuf_.data();
  for (int r = 0; r < size_; ++r)
    for (int k = 0; k < recv_count_[r]; ++k) {
      const std::size_t i = recv_first_[r] + k;
      for (const auto& f : fields) {
        std::memcpy(static_cast<char*>(f.data) + f.bytes * i, q, f.bytes);
        q += f.bytes;
      }
    }
  refresh_s_ += MPI_Wtime() - t0;
}

double MpiDomain::global_min(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return v;
}

void MpiDomain::global_sum(std::vector<double>& v) {
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, comm_);
}

Particles MpiDomain::copy_to_first(const Particles& p, const std::vector<std::uint8_t>& flags) {
  std::vector<double> out;
  for (std::size_t i = 0; i < flags.size() && i < p.size(); ++i)
    if (flags[i]) pack(p, i, out);
  const std::vector<double> all = gather_to_first(comm_, out);
  Particles got;
  for (std::size_t k = 0; k < all.size(); k += kRecord) append(got, &all[k]);
  return got;
}

std::vector<std::int64_t> MpiDomain::share_ids(std::vector<std::int64_t> ids) {
  long long n = static_cast<long long>(ids.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm_);
  ids.resize(n);
  MPI_Bcast(ids.data(), static_cast<int>(n), MPI_INT64_T, 0, comm_);
  return ids;
}

long long MpiDomain::exclusive_prefix(long long v, long long& total) {
  long long before = 0;
  MPI_Exscan(&v, &before, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  if (rank_ == 0) before = 0;  // MPI_Exscan leaves rank 0's result undefined
  MPI_Allreduce(&v, &total, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  return before;
}

bool MpiDomain::any(bool b) {
  int v = b ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, comm_);
  return v != 0;
}

void MpiDomain::agree(const std::string& error) {
  int first = error.empty() ? size_ : rank_;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm_);
  if (first == size_) return;
  int len = static_cast<int>(error.size());
  MPI_Bcast(&len, 1, MPI_INT, first, comm_);
  std::string msg = error;
  msg.resize(len);
  MPI_Bcast(msg.data(), len, MPI_CHAR, first, comm_);
  throw fsi::RunError(msg + " (rank " + std::to_string(first) + " of " + std::to_string(size_) +
                      ")");
}

void MpiDomain::gather(Solver& s) {
  // Called before every frame, timeseries row and probe sample (the water-entry and
  // penetration probes sample every step): rank 0's own rows stay, the others' are appended in
  // rank order (the order of a frame does not matter to its readers).
  Particles& p = s.particles();
  std::vector<double> mine;
  if (rank_ != 0) {
    mine.reserve(owned_ * kRecord);
    for (std::size_t i = 0; i < owned_; ++i) pack(p, i, mine);
  }
  const std::vector<double> all = gather_to_first(comm_, mine);
  if (rank_ != 0) return;
  saved_ = p;  // rank 0's rows, halo included, as restore() puts them back
  std::vector<std::int32_t> own(owned_);
  std::iota(own.begin(), own.end(), 0);
  p.permute(own);
  for (std::size_t k = 0; k < all.size(); k += kRecord) append(p, &all[k]);
  gathered_ = true;
}

void MpiDomain::restore(Solver& s) {
  if (!gathered_) return;
  s.particles() = std::move(saved_);
  saved_ = Particles{};
  gathered_ = false;
}

std::vector<double> MpiDomain::gather_values(double v) const {
  std::vector<double> all(rank_ == 0 ? size_ : 0);
  MPI_Gather(&v, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, comm_);
  return all;
}

}  // namespace mps
