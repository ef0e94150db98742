// Shared by the bad-input tests (issue 34): real processes started from build/bin, their last
// line and exit status, output folders under build/test_out/bad_input.
#pragma once

#include <gtest/gtest.h>
#include <sys/prctl.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../coupling/spawn.hpp"

namespace fsi::bad_input {

using namespace fsi::test;

/// A fresh folder under the build tree.
inline std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(FSI_BINARY_DIR) + "/test_out/bad_input/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// The last non-empty line of a log.
inline std::string last_line(const std::string& path) {
  std::string last;
  for (const auto& l : lines(path))
    if (!l.empty()) last = l;
  return last;
}

inline bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

/// Whether a process exists (and is not a zombie waiting for its parent).
inline bool alive(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] != 'Z';
}

/// The children of `parent` (from /proc).
inline std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const pid_t pid = std::atoi(e.path().filename().c_str());
    if (pid <= 0) continue;
    std::ifstream in(e.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = text.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(text.substr(close + 2));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(pid);
  }
  return out;
}

}  // namespace fsi::bad_input
