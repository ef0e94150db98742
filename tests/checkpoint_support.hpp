// Shared by the checkpoint / restart tests (tests/fluid_mps/test_checkpoint.cc,
// tests/coupled_scenes/test_checkpoint_coupled.cc): killing a real process at a chosen step,
// and comparing what two runs wrote bit for bit (HDF5 frames dataset by dataset, checkpoints
// array by array).
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/spawn.hpp"
#include "fsi/checkpoint.hpp"

namespace ckpt_test {

namespace fs = std::filesystem;
using fsi::test::Process;

/// The step of the last complete row of a timeseries.csv whose third column is the step (fluid
/// alone: "t,dt,step,..."); -1 when there is none yet.
inline long last_step(const std::string& csv, int column = 2) {
  std::ifstream in(csv);
  std::string line, last;
  std::getline(in, line);  // header
  while (std::getline(in, line))
    if (!in.eof()) last = line;  // a line without its newline may be half written
  if (last.empty()) return -1;
  std::stringstream ss(last);
  std::string cell;
  for (int c = 0; c <= column; ++c) std::getline(ss, cell, ',');
  return std::strtol(cell.c_str(), nullptr, 10);
}

/// Waits until `csv` shows a row of step >= `step` (or the process ends), then SIGKILLs the
/// process; returns the step of the last row it had written.
inline long kill_at_step(Process& p, const std::string& csv, long step, double timeout_s,
                         int column = 2) {
  const double t0 = fsi::test::now_s();
  while (fsi::test::now_s() - t0 < timeout_s) {
    int status = 0;
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return -1;  // it finished first
    }
    if (last_step(csv, column) >= step) break;
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  kill(p.pid, SIGKILL);
  int status = 0;
  waitpid(p.pid, &status, 0);
  p.code = 128 + SIGKILL;
  return last_step(csv, column);
}

/// Kills `p` with SIGKILL while it writes a checkpoint: as soon as `dir` holds a `<name>.tmp`
/// (the file a checkpoint is written to before its rename, fsi/checkpoint.hpp) beside exactly
/// `nth` - 1 finished checkpoints (with checkpoint_keep = 0, so none is deleted). Counting the
/// finished files rather than the .tmp names seen makes a write that the polling missed on a
/// loaded machine harmless: the attempt is given up ("") instead of killing a later write.
/// Returns the .tmp's path if it still exists after the kill (the kill landed inside the
/// write), "" if the write finished first, an earlier write was missed or the run ended.
inline std::string kill_during_write(Process& p, const std::string& dir, int nth,
                                     double timeout_s) {
  namespace fs = std::filesystem;
  const double t0 = fsi::test::now_s();
  std::string tmp;
  bool missed = false;
  while (tmp.empty() && !missed && fsi::test::now_s() - t0 < timeout_s) {
    int status = 0;
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return "";
    }
    std::error_code ec;
    std::string found;
    int finished = 0;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string f = it->path().string();
      if (f.size() > 4 && f.compare(f.size() - 4, 4, ".tmp") == 0)
        found = f;
      else
        ++finished;
    }
    if (finished >= nth) missed = true;  // the nth write came and went between two polls
    if (!found.empty() && finished == nth - 1) tmp = found;
  }
  kill(p.pid, SIGKILL);
  int status = 0;
  waitpid(p.pid, &status, 0);
  p.code = 128 + SIGKILL;
  return !tmp.empty() && fs::exists(tmp) ? tmp : "";
}

/// Every dataset of an HDF5 file, as doubles (frames hold doubles and uint32 connectivity).
inline std::map<std::string, std::vector<double>> read_h5(const std::string& path) {
  std::map<std::string, std::vector<double>> out;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  hsize_t n = 0;
  H5Gget_num_objs(f, &n);
  for (hsize_t i = 0; i < n; ++i) {
    char name[256];
    H5Gget_objname_by_idx(f, i, name, sizeof name);
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) continue;
    hid_t s = H5Dget_space(d);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(s);
    H5Dclose(d);
    out[name] = std::move(v);
  }
  H5Fclose(f);
  return out;
}

/// The frames of `name` (particles, walls, structure ...) in two output folders are the same
/// frames with the same values, bit for bit; returns how many were compared.
/// `stem`: the frame files' path before the index (PointFrameWriter's default: name/frame_).
inline int expect_same_frames(const std::string& a, const std::string& b, const std::string& name,
                              std::string stem = "") {
  if (stem.empty()) stem = name + "/frame_";
  EXPECT_EQ(fsi::test::slurp(a + "/" + name + ".xdmf"), fsi::test::slurp(b + "/" + name + ".xdmf"))
      << name << ".xdmf differs between " << a << " and " << b;
  int frames = 0;
  for (int i = 0;; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06d.h5", i);
    const std::string fa = a + "/" + stem + buf, fb = b + "/" + stem + buf;
    if (!fs::exists(fa)) break;
    const auto da = read_h5(fa), db = read_h5(fb);
    EXPECT_FALSE(da.empty()) << fa;
    for (const auto& [k, v] : da) {
      const auto it = db.find(k);
      if (it == db.end()) {
        ADD_FAILURE() << fb << " has no " << k;
        continue;
      }
      EXPECT_TRUE(v == it->second) << name << " frame " << i << " dataset " << k << " differs";
    }
    ++frames;
  }
  return frames;
}

/// The newest checkpoint of `program` in `dir`, read without the case checks (tests only).
inline fsi::State newest_state(const std::string& dir, const std::string& program) {
  return fsi::read_checkpoint_file(fsi::find_checkpoint(dir, program));
}

/// Every array under `prefix` is equal in both states (bitwise for reals).
inline void expect_same_state(const fsi::State& a, const fsi::State& b, const std::string& prefix) {
  int compared = 0;
  for (const auto& [k, v] : a.items()) {
    if (k.compare(0, prefix.size(), prefix) != 0) continue;
    // Run-time figures (seconds) differ between runs by nature.
    if (k.size() > 2 && (k.substr(k.size() - 2) == "_s" || k.find("time_s") != std::string::npos))
      continue;
    const auto it = b.items().find(k);
    ASSERT_NE(it, b.items().end()) << k;
    EXPECT_TRUE(v == it->second) << "state entry " << k << " differs";
    ++compared;
  }
  EXPECT_GT(compared, 0) << "nothing under " << prefix;
}

/// A random integer in [lo, hi], printed so that a failure can be replayed.
inline long random_between(long lo, long hi) {
  std::random_device rd;
  std::mt19937 g(rd());
  const long v = std::uniform_int_distribution<long>(lo, hi)(g);
  std::printf("random step in [%ld, %ld]: %ld\n", lo, hi, v);
  return v;
}

}  // namespace ckpt_test
