// scene.xdmf: one XDMF file that shows a run's fluid and structure together in ParaView
// (docs/output.md). It holds no data: each time step is a spatial collection whose blocks point
// at the HDF5 frames the solvers wrote (their own .xdmf files stay as they are), under names that
// are the same in every time step.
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

/// Writes `path` (atomically): one time step per frame time of sources[0], each with one block
/// per source that has frames. A source whose file is missing or has no frames is left out
/// (e.g. a run that failed before its first frame); paths inside are relative to `path`.
/// Throws RunError when a file exists but cannot be read.
SceneIndex write_scene_index(const std::string& path, const std::vector<SceneSource>& sources);

}  // namespace fsi::launcher
