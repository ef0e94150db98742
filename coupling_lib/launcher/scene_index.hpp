// scene.xdmf: one XDMF file that shows a run's fluid and structure together in ParaView
// (docs/output.md). It holds no data: one block per source (particles, walls, structure), each a
// time series at the same times whose frames point at the HDF5 files the solvers wrote (their
// own .xdmf files stay as they are).
#pragma once

#include <string>
#include <vector>

namespace fsi::launcher {

struct SceneSource {
  enum class Pairing {
    same_time,  // a frame at the scene time (within 1e-9 s per s), or the time step is left out
    latest      // the last frame at or before the scene time (walls written once when static)
  };
  std::string block;  // the block's name in every time step: "particles", "walls", "structure"
  std::string xdmf;   // the solver's index, written by fsi::PointFrameWriter
  Pairing pairing = Pairing::same_time;
};

struct SceneIndex {
  int frames = 0;                   // time steps in scene.xdmf
  int left_out = 0;                 // times of the first source without a frame of every other one
  std::vector<std::string> blocks;  // the blocks of every time step (sources with frames)
};

/// Writes `path` (atomically): one time step per frame time of sources[0] at which every other
/// source has a frame, one block per source that has frames. A source whose file is missing or has
/// no frames is left out (e.g. a run that failed before its first frame); paths inside are relative
/// to `path`. Throws RunError when a file exists but cannot be read.
SceneIndex write_scene_index(const std::string& path, const std::vector<SceneSource>& sources);

}  // namespace fsi::launcher
