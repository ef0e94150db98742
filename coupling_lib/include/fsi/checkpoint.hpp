// Checkpoints: a program's complete State (fsi/state.hpp) in one HDF5 file, so that a run killed,
// crashed or out of time continues bit for bit (docs/running.md, "Checkpoint and restart").
//
//   OUT/checkpoints/<program>_<index>.h5   index: the step (a run alone) or the exchange (coupled:
//                                          both sides write the same index, the launcher pairs
//                                          them by it)
// A file is written as <name>.tmp and renamed when complete (and synced), so a kill during the
// write leaves the previous checkpoints intact; a truncated or foreign file is refused on reading.
// Every checkpoint carries "meta/...": program, program version, the case's restart hash
// (restart_hash), the thread count, the index and the simulated time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/cli.hpp"
#include "fsi/state.hpp"

namespace fsi {

/// The program version written into checkpoints and compared on restart.
const char* program_version();

/// FNV-1a hash of the case with the keys a restart may change set to fixed values: end_time (a
/// finished run is extended with --set end_time=...), output.checkpoint_interval and
/// output.checkpoint_keep (writing checkpoints changes no result). Every other key (and
/// override) is part of it.
std::uint64_t restart_hash(const CaseFile& c);

/// OUT/checkpoints.
std::string checkpoint_dir(const std::string& out_dir);
/// OUT/checkpoints/<program>_<index, 12 digits>.h5.
std::string checkpoint_path(const std::string& out_dir, const std::string& program,
                            std::int64_t index);

struct CheckpointEntry {
  std::int64_t index;
  std::string path;
};
/// The complete (renamed) checkpoints of `program` in OUT/checkpoints, oldest first; .tmp files
/// of an interrupted write are not listed.
std::vector<CheckpointEntry> list_checkpoints(const std::string& out_dir,
                                              const std::string& program);

/// What every checkpoint's "meta/" says about where it came from.
struct CheckpointMeta {
  std::string program;
  std::uint64_t case_hash = 0;
  std::int64_t threads = 1;
  std::int64_t index = 0;
  double time = 0.0;
};

/// Writes `state` plus meta/ to checkpoint_path(out_dir, meta.program, meta.index) through a
/// temporary file, then deletes the oldest checkpoints of the program beyond `keep` (0: keep
/// all). Returns the file's size in bytes. Throws RunError when the disk refuses.
std::uint64_t write_checkpoint(const std::string& out_dir, const CheckpointMeta& meta, State state,
                               int keep);

/// Reads a checkpoint and refuses (InputError, one line naming the file) a file that is
/// truncated or not HDF5, of another program or program version, of another case (restart
/// hash), or of another thread count when `threads_matter` (results depend on it).
State read_checkpoint(const std::string& path, const CheckpointMeta& expect, bool threads_matter);

/// The file's content, refused only when unreadable, truncated or incomplete (tools, tests).
State read_checkpoint_file(const std::string& path);

/// --restart-at INDEX of a command line (-1 without it); InputError for a value that is not an
/// index, or without --restart.
std::int64_t restart_index(const CommandLine& cl);

/// The checkpoint to resume from in OUT: the newest of `program`, or the one of `index` when
/// index >= 0. InputError when there is none.
std::string find_checkpoint(const std::string& out_dir, const std::string& program,
                            std::int64_t index = -1);

}  // namespace fsi
