// The top-level case key `dimension` (issue 17): 3 (the default) for a 3D scene, 2 for a plane
// scene in the x-z plane with z up. Every program of a scene reads it through this one function,
// so that the key means the same everywhere (the coupling handshake compares it, PROTOCOL.md).
// In 2D, vectors keep their three components (x, y, z) with y = 0, and masses, forces and
// energies are per metre of depth along y.
#pragma once

namespace fsi {

class CaseFile;

/// Reads `dimension` (default 3). Throws InputError "<where>: dimension = <v>: expected 2 (a
/// plane scene in the x-z plane) or 3" for any other value.
int read_dimension(const CaseFile& c);

}  // namespace fsi
