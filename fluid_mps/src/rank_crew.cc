#include "rank_crew.hpp"

#include <cstdio>
#include <exception>

#include "fsi/error.hpp"

namespace mps {

void RankCrew::command(int what, double arg) {
  double msg[2] = {double(what), arg};
  MPI_Bcast(msg, 2, MPI_DOUBLE, 0, d_.comm());
}

RankCrew::~RankCrew() {
  if (d_.rank() == 0) command(kExit, double(status_));
}

void RankCrew::share(std::vector<double>& v) {
  long long n = static_cast<long long>(v.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, d_.comm());
  v.resize(n);
  MPI_Bcast(v.data(), static_cast<int>(n), MPI_DOUBLE, 0, d_.comm());
}

void RankCrew::share(std::vector<std::uint32_t>& v) {
  long long n = static_cast<long long>(v.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, d_.comm());
  v.resize(n);
  MPI_Bcast(v.data(), static_cast<int>(n), MPI_UINT32_T, 0, d_.comm());
}

void RankCrew::share_bodies() {
  Solver& s = *scene_.solver;
  for (std::size_t b = 0; b < s.bodies(); ++b) {
    const HexBody& hb = s.body(static_cast<int>(b));
    std::vector<double> x = hb.positions(), v = hb.velocities(), a = hb.accelerations();
    share(x), share(v), share(a);
    if (d_.rank() != 0) s.set_body_state(static_cast<int>(b), x, v, a);
  }
}

double RankCrew::step(double dt_limit) {
  command(kStep, dt_limit);
  share_bodies();
  return scene_.solver->step(dt_limit);
}

void RankCrew::add_body(int body, bool no_slip, const std::vector<std::uint32_t>& hexes) {
  command(kAddBody, no_slip ? 1.0 : 0.0);
  Solver& s = *scene_.solver;
  std::vector<double> x = s.body(body).positions();
  std::vector<std::uint32_t> h = hexes;
  share(x), share(h);
  share_bodies();
}

RankFigures RankCrew::figures() {
  command(kFigures, 0.0);
  return collect();
}

RankFigures RankCrew::collect() {
  const Solver& s = *scene_.solver;
  RankFigures f;
  f.owned = d_.gather_values(double(d_.owned()));
  f.halo = d_.gather_values(double(d_.halo_rows()));
  f.pair_evaluations = d_.gather_values(double(s.pair_evaluations()));
  f.pass_s = d_.gather_values(s.pass_seconds());
  f.refresh_s = d_.gather_values(d_.refresh_seconds());
  f.distribute_s = d_.gather_values(d_.distribute_seconds());
  f.cpu_s = d_.gather_values(cpu_());
  f.distributions = d_.gather_values(double(d_.distributions()));
  f.migrated = d_.gather_values(double(d_.migrated()));
  const auto& rc = s.refinement_counts();
  f.splits = d_.gather_values(double(rc.splits));
  f.merges = d_.gather_values(double(rc.merges));
  f.added = d_.gather_values(double(rc.net()));
  return f;
}

int RankCrew::follow() {
  Solver& s = *scene_.solver;
  for (;;) {
    double msg[2];
    MPI_Bcast(msg, 2, MPI_DOUBLE, 0, d_.comm());
    const int what = static_cast<int>(msg[0]);
    try {
      switch (what) {
        case kStep:
          share_bodies();  // the prescribed motions and the structure, as rank 0 has them
          s.step(msg[1]);
          break;
        case kAddBody: {
          std::vector<double> x;
          std::vector<std::uint32_t> h;
          share(x), share(h);
          s.add_hex_body("structure", msg[1] != 0.0, x, h);
          share_bodies();
          s.compute_number_density();  // n and the surface flags with the body (frame 0)
          break;
        }
        case kGather:
          d_.gather(s);  // rank 0 collects; this rank's rows stay
          break;
        case kFigures:
          collect();
          break;
        case kExit:
          return static_cast<int>(msg[1]);
        default:
          throw std::logic_error("unknown command from rank 0");
      }
    } catch (const fsi::RunError&) {
      // Every rank threw it together (MpiDomain::agree): rank 0 reports it and ends the run.
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fluid_mps (rank %d): %s\n", d_.rank(), e.what());
      MPI_Abort(d_.comm(), 1);
    }
  }
}

}  // namespace mps
