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

void RankCrew::step(double dt_limit) {
  command(kStep, dt_limit);
  scene_.solver->step(dt_limit);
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
          scene_.apply_motions(s.time());
          s.step(msg[1]);
          break;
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
