// Running the fluid_mps executable from tests and reading what it wrote.
#pragma once

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace mps_test {

struct RunResult {
  int rc = -1;
  std::string err;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// Runs fluid_mps with `args`, stderr captured.
inline RunResult run_fluid(const std::string& args, const std::string& tag) {
  const std::string err = std::string(FSI_BINARY_DIR) + "/fluid_test_" + tag + ".err";
  // One thread unless told otherwise: the suite shares the machine (ctest -j), and OpenMP
  // barriers on an oversubscribed machine cost more than a second thread gains on small scenes.
  const std::string threads = std::getenv("OMP_NUM_THREADS") ? "" : "OMP_NUM_THREADS=1 ";
  const std::string cmd =
      threads + std::string(FSI_BINARY_DIR) + "/bin/fluid_mps " + args + " 2> " + err;
  const int st = std::system(cmd.c_str());
  RunResult r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_text(err);
  return r;
}

/// A number from summary.json text: the first `"key": value`.
inline double json_number(const std::string& json, const std::string& key) {
  const auto k = json.find("\"" + key + "\"");
  if (k == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + json.find(':', k) + 1, nullptr);
}

/// The i-th component of a `"key": [a, b, c]` array found after `after` in summary.json.
inline double json_array_item(const std::string& json, const std::string& after,
                              const std::string& key, int i) {
  auto k = json.find("\"" + after + "\"");
  if (k == std::string::npos) return std::nan("");
  k = json.find("\"" + key + "\"", k);
  if (k == std::string::npos) return std::nan("");
  const char* s = json.c_str() + json.find('[', k) + 1;
  char* end = nullptr;
  double v = 0;
  for (int q = 0; q <= i; ++q) {
    v = std::strtod(s, &end);
    s = end + 1;
  }
  return v;
}

}  // namespace mps_test
