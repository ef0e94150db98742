// Shared by the coupling integration tests: run the stand-in fluid and structure_rigid as real
// processes, read their CSV and JSON output.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "spawn.hpp"

namespace fsi::test {

inline std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::size_t a = 0;
  for (;;) {
    std::size_t b = s.find(sep, a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return out;
    a = b + 1;
  }
}

/// Rows of a CSV file as numbers (header skipped).
inline std::vector<std::vector<double>> csv(const std::string& path) {
  std::vector<std::vector<double>> rows;
  auto ls = lines(path);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    std::vector<double> r;
    for (const auto& f : split(ls[i])) r.push_back(std::strtod(f.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

/// The number after "key": in a summary.json (first occurrence); NaN when absent.
inline double json_number(const std::string& text, const std::string& key, int index = 0) {
  std::size_t p = text.find("\"" + key + "\":");
  if (p == std::string::npos) return std::nan("");
  p += key.size() + 3;
  while (p < text.size() && (text[p] == ' ' || text[p] == '[')) ++p;
  for (int i = 0; i < index; ++i) p = text.find(',', p) + 1;
  return std::strtod(text.c_str() + p, nullptr);
}

struct Pair {
  Process fluid, structure;
  std::string dir;
  std::string fluid_out() const { return dir + "/fluid"; }
  std::string structure_out() const { return dir + "/structure"; }
};

/// Starts fsi_fluid_peer (binds) and structure_rigid (connects) on `endpoint`.
inline Pair start_pair(const std::string& name, const std::string& case_file,
                       const std::string& endpoint, const std::vector<std::string>& peer_args,
                       const std::vector<std::string>& sets = {},
                       const std::vector<std::string>& structure_sets = {}) {
  Pair p;
  p.dir = out_dir(name);
  std::vector<std::string> f = {bin("fsi_fluid_peer"), case_file,    "--out",
                                p.fluid_out(),         "--endpoint", endpoint};
  for (const auto& s : sets) f.push_back("--set"), f.push_back(s);
  for (const auto& a : peer_args) f.push_back(a);
  p.fluid = start(f, p.dir + "/fluid.log");
  std::vector<std::string> s = {bin("structure_rigid"), case_file,    "--out",
                                p.structure_out(),      "--endpoint", endpoint};
  for (const auto& x : sets) s.push_back("--set"), s.push_back(x);
  for (const auto& x : structure_sets) s.push_back("--set"), s.push_back(x);
  p.structure = start(s, p.dir + "/structure.log");
  return p;
}

inline std::string plate_case() { return source("tests/coupling/cases/oscillating_plate.toml"); }
inline std::string block_case() { return source("tests/coupling/cases/free_block.toml"); }

}  // namespace fsi::test
