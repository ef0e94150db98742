// The C API (fsi_coupling.h) over StructureEndpoint. Every entry point catches every exception:
// InputError becomes FSI_ERROR_INPUT, anything else FSI_ERROR_RUN, and the message is kept for
// fsi_last_error(). Nothing of C++ leaves this file.
#include "fsi_coupling.h"

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/coupling/structure_endpoint.hpp"
#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi_interface/protocol.hpp"

// The header's macro (generated from protocol.hpp by CMake) is what a C program compiles
// against: it must be the version this library speaks.
static_assert(FSI_COUPLING_PROTOCOL_VERSION == fsi::wire::kProtocolVersion,
              "fsi_coupling_version.h is stale: re-run CMake");

struct fsi_structure {
  fsi::CaseFile case_file;
  fsi::coupling::Settings settings;
  std::string solver, out_dir, peer;
  double own_dt = 0;
  std::unique_ptr<fsi::coupling::StructureEndpoint> endpoint;
  bool can_repeat = false;        // fsi_structure_set_can_repeat()
  std::uint64_t resume_step = 0;  // fsi_structure_resume()
  double resume_time = 0;
};

namespace {

thread_local std::string g_last_error;
// The most nodes (and cells) an interface may declare: 1e8 nodes hold 7 GB in x, v and f.
constexpr std::uint32_t kMaxInterfaceNodes = 100000000;

// Runs `f`, turning an exception into a return code and the thread's last error.
template <class F>
int guarded(F&& f) noexcept {
  try {
    g_last_error.clear();
    return f();
  } catch (const fsi::InputError& e) {
    g_last_error = e.what();
    return FSI_ERROR_INPUT;
  } catch (const std::exception& e) {
    g_last_error = e.what();
    return FSI_ERROR_RUN;
  } catch (...) {
    g_last_error = "unknown error";
    return FSI_ERROR_RUN;
  }
}

void need(const void* p, const char* what) {
  if (!p) throw fsi::InputError(std::string(what) + " is NULL");
}

fsi::coupling::StructureEndpoint& connected(fsi_structure* s, const char* call) {
  need(s, "the fsi_structure handle");
  if (!s->endpoint) throw fsi::InputError(std::string(call) + " before fsi_structure_handshake");
  return *s->endpoint;
}

}  // namespace

extern "C" {

int fsi_protocol_version(void) { return fsi::wire::kProtocolVersion; }

const char* fsi_library_version(void) { return FSI_COUPLING_LIBRARY_VERSION; }

const char* fsi_last_error(void) { return g_last_error.c_str(); }

int fsi_structure_open(int argc, char* const* argv, const char* solver, double own_dt,
                       fsi_structure** out) {
  if (out) *out = nullptr;
  return guarded([&] {
    need(out, "out");
    need(argv, "argv");
    need(solver, "solver");
    // A NaN or negative step would pass the handshake and then limit every window to nothing.
    if (!std::isfinite(own_dt) || own_dt < 0)
      throw fsi::InputError("own_dt = " + std::to_string(own_dt) +
                            ": the structure's nominal step must be a finite number of seconds "
                            ">= 0 (0: not limited)");
    if (argc < 0) throw fsi::InputError("argc = " + std::to_string(argc) + ": must be >= 0");
    std::vector<char*> args(argv, argv + argc);
    const fsi::CommandLine cl = fsi::parse_command_line(argc, args.data(), {"--endpoint"});
    if (cl.help) throw fsi::InputError("--help: the program prints its own help");
    fsi::CaseFile c = fsi::CaseFile::load(cl.case_path, cl.overrides);
    const std::string endpoint = cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : "";
    auto s = std::unique_ptr<fsi_structure>(
        new fsi_structure{std::move(c), {}, solver, cl.out_dir, "", own_dt, nullptr});
    s->settings = fsi::coupling::read_settings(s->case_file, endpoint);
    fsi::make_output_dir(s->out_dir);
    fsi::write_file_atomic(s->out_dir + "/case.resolved.toml", s->case_file.resolved_toml());
    *out = s.release();
    return FSI_OK;
  });
}

int fsi_case_has(const fsi_structure* s, const char* key) {
  if (!s || !key) return 0;
  try {
    return s->case_file.has(key) ? 1 : 0;
  } catch (...) {
    return 0;
  }
}

int fsi_case_double(const fsi_structure* s, const char* key, const double* fallback,
                    double* value) {
  return guarded([&] {
    need(s, "the fsi_structure handle"), need(key, "key"), need(value, "value");
    if (!fallback && !s->case_file.has(key)) {
      g_last_error = "missing key '" + std::string(key) + "' in " + s->case_file.path();
      return FSI_ERROR_MISSING;
    }
    *value = fallback ? s->case_file.get_double(key, *fallback) : s->case_file.get_double(key);
    return FSI_OK;
  });
}

int fsi_case_vector(const fsi_structure* s, const char* key, size_t n, const double* fallback,
                    double* values) {
  return guarded([&] {
    need(s, "the fsi_structure handle"), need(key, "key"), need(values, "values");
    if (!fallback && !s->case_file.has(key)) {
      g_last_error = "missing key '" + std::string(key) + "' in " + s->case_file.path();
      return FSI_ERROR_MISSING;
    }
    const std::vector<double> v =
        fallback ? s->case_file.get_vector(key, n, std::vector<double>(fallback, fallback + n))
                 : s->case_file.get_vector(key, n);
    std::copy(v.begin(), v.end(), values);
    return FSI_OK;
  });
}

int fsi_case_string(const fsi_structure* s, const char* key, const char* fallback, char* buf,
                    size_t size) {
  return guarded([&] {
    need(s, "the fsi_structure handle"), need(key, "key"), need(buf, "buf");
    if (!fallback && !s->case_file.has(key)) {
      g_last_error = "missing key '" + std::string(key) + "' in " + s->case_file.path();
      return FSI_ERROR_MISSING;
    }
    const std::string v =
        fallback ? s->case_file.get_string(key, fallback) : s->case_file.get_string(key);
    if (v.size() + 1 > size)
      throw fsi::InputError(s->case_file.where(key) + ": " + key + ": the value has " +
                            std::to_string(v.size()) + " bytes, the buffer " +
                            std::to_string(size));
    std::memcpy(buf, v.c_str(), v.size() + 1);
    return FSI_OK;
  });
}

const char* fsi_structure_out_dir(const fsi_structure* s) { return s ? s->out_dir.c_str() : ""; }

double fsi_structure_end_time(const fsi_structure* s) { return s ? s->settings.end_time : 0.0; }

int fsi_structure_dimension(const fsi_structure* s) { return s ? s->settings.dimension : 0; }

int fsi_structure_handshake(fsi_structure* s, uint32_t node_count, const uint32_t* cells,
                            uint32_t cell_count) {
  return guarded([&] {
    need(s, "the fsi_structure handle");
    if (cell_count > 0) need(cells, "cells");
    if (s->endpoint) throw fsi::InputError("fsi_structure_handshake called twice");
    // A negative count passed through an unsigned parameter arrives as 4294967295 or so: no
    // interface has that many nodes (72 bytes each for x, v and f alone).
    if (node_count > kMaxInterfaceNodes || cell_count > kMaxInterfaceNodes)
      throw fsi::InputError("fsi_structure_handshake: " + std::to_string(node_count) + " nodes, " +
                            std::to_string(cell_count) + " cells: more than the " +
                            std::to_string(kMaxInterfaceNodes) +
                            " an interface may have (a negative count converted to unsigned?)");
    // A --set the structure never read is a typo (or a key of no program): said before the run,
    // as every program of the project does. The sections of the fluid and the launcher are
    // theirs to check; structure.solver is the launcher's.
    s->case_file.mark_used("structure.solver");
    s->case_file.check_overrides_used(
        {"fluid", "output", "coupling", "limits", "coarsen", "gravity", "end_time", "dimension"});
    fsi::coupling::InterfaceLayout layout;
    layout.node_count = node_count;
    // The case's dimension decides the cells: hexahedra of 8 or (2D) quadrilaterals of 4.
    layout.dimension = static_cast<std::uint32_t>(s->settings.dimension);
    layout.cells.assign(cells, cells + layout.nodes_per_cell() * std::size_t(cell_count));
    try {
      layout.check("structure (" + s->solver + ")");
    } catch (const fsi::RunError& e) {
      throw fsi::InputError(e.what());  // the caller's layout is input, not a run-time event
    }
    s->endpoint = std::make_unique<fsi::coupling::StructureEndpoint>(
        s->settings, s->solver, s->own_dt, s->out_dir + "/coupling_trace.csv");
    if (s->resume_step > 0 || s->resume_time > 0)
      s->endpoint->resume(s->resume_step, s->resume_time);
    s->endpoint->set_can_repeat(s->can_repeat);
    s->peer = s->endpoint->handshake(layout).solver;
    return FSI_OK;
  });
}

int fsi_structure_resume(fsi_structure* s, uint64_t step, double time) {
  return guarded([&] {
    need(s, "the fsi_structure handle");
    if (s->endpoint) throw fsi::InputError("fsi_structure_resume after fsi_structure_handshake");
    if (!std::isfinite(time) || time < 0)
      throw fsi::InputError("fsi_structure_resume: time " + std::to_string(time));
    s->resume_step = step, s->resume_time = time;
    return FSI_OK;
  });
}

const char* fsi_structure_peer(const fsi_structure* s) { return s ? s->peer.c_str() : ""; }

int fsi_structure_checkpoint_requested(const fsi_structure* s) {
  return s && s->endpoint && s->endpoint->checkpoint_requested() ? 1 : 0;
}

int fsi_structure_send_state(fsi_structure* s, const double* x, const double* v) {
  return guarded([&] {
    auto& ep = connected(s, "fsi_structure_send_state");
    need(x, "x"), need(v, "v");
    ep.send_state(x, v);
    return FSI_OK;
  });
}

int fsi_structure_receive_forces(fsi_structure* s, double* f, double* dt) {
  return guarded([&] {
    auto& ep = connected(s, "fsi_structure_receive_forces");
    need(f, "f"), need(dt, "dt");
    double window = 0;
    if (!ep.receive_forces(f, window)) return FSI_FINISHED;
    *dt = window;
    return FSI_OK;
  });
}

int fsi_structure_exchange(fsi_structure* s, const double* x, const double* v, double* f,
                           double* dt) {
  const int rc = fsi_structure_send_state(s, x, v);
  return rc == FSI_OK ? fsi_structure_receive_forces(s, f, dt) : rc;
}

int fsi_structure_set_can_repeat(fsi_structure* s, int can) {
  return guarded([&] {
    need(s, "the fsi_structure handle");
    if (s->endpoint)
      throw fsi::InputError("fsi_structure_set_can_repeat after fsi_structure_handshake");
    s->can_repeat = can != 0;
    return FSI_OK;
  });
}

int fsi_structure_window_repeated(const fsi_structure* s) {
  return s && s->endpoint && s->endpoint->window_repeated() ? 1 : 0;
}

uint64_t fsi_structure_step(const fsi_structure* s) {
  return s && s->endpoint ? s->endpoint->step() : 0;
}

double fsi_structure_time(const fsi_structure* s) {
  return s && s->endpoint ? s->endpoint->time() : 0.0;
}

int fsi_structure_goodbye(fsi_structure* s) {
  return guarded([&] {
    connected(s, "fsi_structure_goodbye").goodbye();
    return FSI_OK;
  });
}

void fsi_structure_fail(fsi_structure* s, const char* why) {
  try {
    if (s && s->endpoint) s->endpoint->fail(why ? why : "stopped on an error");
  } catch (...) {  // the message's std::string could not be made: nothing else to do
  }
}

void fsi_structure_close(fsi_structure* s) {
  try {
    delete s;  // the endpoint's destructor tells the fluid when the run did not end normally
  } catch (...) {
  }
}

}  // extern "C"
