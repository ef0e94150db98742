// The top-level case key `dimension` (issue 17): 3 (the default) for a 3D scene, 2 for a plane
// scene in the x-z plane with z up. Every program of a scene reads it, and its vectors, through
// this file, so that the key and the 2D vector rule mean the same everywhere (the coupling
// handshake compares the dimension, PROTOCOL.md).
//
// The 2D vector rule (docs/case_keys.md "Plane scenes"): a vector key is written [x, z] or, as
// in a 3D file, [x, y, z]; a point's (position, corner, extent, count) y is ignored, so that
// `--set dimension=2` runs a 3D case file's x-z section; a direction's (gravity, velocity,
// amplitude, force) y must be 0, as anything else would push the body or the water out of the
// plane. Masses, forces and energies are then per metre of depth along y, and every program's
// summary.json says so under the one key kPerDepthKey.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace fsi {

class CaseFile;

/// Reads `dimension` (default 3). Throws InputError "<where>: dimension = <v>: must be 2 (a
/// plane scene in the x-z plane) or 3" for any other value.
int read_dimension(const CaseFile& c);

/// The summary.json key, in every program, of a plane scene's line on its per-depth units.
inline constexpr const char* kPerDepthKey = "per_metre_of_depth";

/// What a vector of a plane scene is (read_plane_vector).
enum class PlaneVector {
  point,     // y ignored (the x-z section of a 3D file)
  direction  // y must be 0 (the scene stays in the plane)
};

/// A vector key: three numbers in 3D (CaseFile::get_vector's messages); in 2D [x, z] or
/// [x, y, z] as `kind` says, returned as (x, y_2d, z): y_2d is 0 for positions, or what the
/// caller's y means in the plane (the one metre of depth of an extent). `fallback` (3 numbers)
/// when the key is absent, nullptr: required. Throws InputError naming the key.
std::array<double, 3> read_plane_vector(const CaseFile& c, int dimension, const std::string& key,
                                        PlaneVector kind,
                                        const std::vector<double>* fallback = nullptr,
                                        double y_2d = 0.0);

}  // namespace fsi
