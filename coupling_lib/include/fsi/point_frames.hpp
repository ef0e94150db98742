// HDF5 + XDMF output of point clouds (particles, ghost cells, rigid-body cells) that ParaView
// opens as a time series. One small HDF5 file per frame, closed before the XDMF index that names it
// is (atomically) rewritten: a run that dies keeps every frame it finished.
#pragma once

#include <string>
#include <vector>

namespace fsi {

struct PointField {
  std::string name;
  int components = 1;        // 1 (scalar) or 3 (vector)
  std::vector<double> data;  // n * components values, interleaved
};

class PointFrameWriter {
 public:
  /// Writes `dir`/`name`.xdmf and the frames `dir`/`name`/frame_NNNNNN.h5.
  PointFrameWriter(const std::string& dir, const std::string& name);
  /// positions: n * 3 interleaved (x, y, z).
  void write(double t, const std::vector<double>& positions, const std::vector<PointField>& fields);
  int frames() const { return static_cast<int>(times_.size()); }

 private:
  void write_index() const;
  std::string dir_, name_;
  std::vector<double> times_;
  std::vector<std::size_t> counts_;
  std::vector<std::vector<std::pair<std::string, int>>> layouts_;
};

}  // namespace fsi
