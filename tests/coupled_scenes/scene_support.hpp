// Shared by the coupled-scene tests: `fsi run` on a case of cases/ as a real process tree, its
// children found through /proc, its CSV and JSON output read back.
#pragma once

#include <dirent.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "../coupling/test_support.hpp"

namespace fsi::scene_test {

using namespace fsi::test;

/// A fresh output folder under the build tree.
inline std::string scene_dir(const std::string& name) {
  std::string d = std::string(FSI_BINARY_DIR) + "/test_out/coupled_scenes/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(std::filesystem::path(d).parent_path());
  return d;
}

/// `fsi run CASE --out DIR --set ...`, one solver thread each (the suite shares the machine).
inline Process fsi_run(const std::string& case_file, const std::string& dir,
                       const std::vector<std::string>& sets) {
  setenv("OMP_NUM_THREADS", "1", 0);
  std::vector<std::string> a = {bin("fsi"), "run", case_file, "--out", dir};
  for (const auto& s : sets) a.push_back("--set"), a.push_back(s);
  return start(a, dir + ".log");
}

/// The pid of the child of `parent` whose command name is `comm` (-1 if none yet).
inline pid_t child_named(pid_t parent, const std::string& comm) {
  DIR* d = opendir("/proc");
  if (!d) return -1;
  pid_t found = -1;
  while (dirent* e = readdir(d)) {
    const pid_t pid = std::atoi(e->d_name);
    if (pid <= 0) continue;
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string name = text.substr(open + 1, close - open - 1);
    std::istringstream rest(text.substr(close + 2));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && name == comm) found = pid;
  }
  closedir(d);
  return found;
}

inline bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

/// Index of a column in a CSV header line.
inline int column(const std::string& csv_path, const std::string& name) {
  const auto ls = lines(csv_path);
  if (ls.empty()) return -1;
  const auto h = split(ls[0]);
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] == name) return static_cast<int>(i);
  return -1;
}

/// The largest value of a CSV column and its time (column 0), and the first time at which the
/// column is not finite (NaN when it always is).
struct ColumnPeak {
  double value = -1e300, t = 0, first_non_finite_t = std::nan("");
};
inline ColumnPeak column_peak(const std::vector<std::vector<double>>& rows, int col) {
  ColumnPeak pk;
  for (const auto& r : rows) {
    if (!std::isfinite(r[col])) {
      if (std::isnan(pk.first_non_finite_t)) pk.first_non_finite_t = r[0];
      continue;
    }
    if (r[col] > pk.value) pk.value = r[col], pk.t = r[0];
  }
  return pk;
}

}  // namespace fsi::scene_test
