// The [structure] section of a case file (and the shared top-level keys), read and checked
// in one place so that every bad value is reported as "<file>:<line>: <key> = <value>: <why>"
// before any mesh is built. structure_fem/README.md is the key reference.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "structure_fem/discretization.hpp"

namespace fsi::fem {

/// A set of boundary faces: box face names ("x-" ... "z+") or mesh boundary ids.
struct FaceSet {
  std::string key;       // the case-file key, for messages
  std::vector<int> ids;  // boundary ids
};

/// A dead load: a total force spread over faces in proportion to area (consistent nodal loads).
struct FaceLoad {
  FaceSet faces;
  std::array<double, 3> force{{0, 0, 0}};  // N, total
};

struct WatchPoint {
  std::string name;
  std::array<double, 3> point{{0, 0, 0}};  // reference position, m
};

struct StructureConfig {
  std::string case_path;
  /// Top-level `dimension`: 3, or 2 for plane strain in the x-z plane (masses, loads, forces and
  /// energies per metre of depth).
  int dimension = 3;
  GeometrySpec geometry;
  std::string material = "saint_venant_kirchhoff";
  double youngs_modulus = 0, poisson_ratio = 0, density = 0;
  FaceSet fixed, wetted;
  double interface_depth = 0;   // m: interface cells reach this deep below the wetted faces
  std::vector<FaceLoad> loads;  // [[structure.load]]: act for the whole run
  bool has_preload = false;
  FaceLoad preload;                  // [structure.preload]: static bend, released at t = 0
  std::string analysis = "dynamic";  // or "static"
  int load_steps = 10;
  std::string integrator = "central_difference";
  double time_step_safety = 0.9;
  double rayleigh_alpha = 0, rayleigh_beta = 0;
  std::array<double, 3> gravity{{0, 0, -9.8}};
  double end_time = 0;
  double frame_interval = 0;       // output.interval; 0: first and last frame only
  double timeseries_interval = 0;  // output.timeseries_interval; 0: every step
  std::vector<WatchPoint> watch;
};

/// Reads and validates. Keys of other programs' sections are not touched: the caller decides
/// (main() marks [fluid] and [coupling] as used, then calls check_all_used()).
StructureConfig read_structure_config(const CaseFile& c);

/// Parses a face name or id string: "x-" -> 0, ..., "z+" -> 5, "7" -> 7; -1 if neither.
int parse_face(const std::string& s);

}  // namespace fsi::fem
