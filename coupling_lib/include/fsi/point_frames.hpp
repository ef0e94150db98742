// HDF5 + XDMF output of point clouds (particles, ghost cells, rigid-body cells) and hexahedral
// meshes (the structure) that ParaView opens as a time series (docs/output.md). One small HDF5
// file per frame, closed before the XDMF index that names it is (atomically) rewritten: a run
// that dies keeps every frame it finished.
//
// Every frame carries its cells' connectivity: a point cloud is written as N one-point vertex
// cells (XDMF Polyvertex, NodesPerElement 1, with its 0..N-1 connectivity array), since
// ParaView's default XDMF reader (Xdmf3ReaderS) makes no cells from a Polyvertex without one and
// shows nothing. Geometry is always where the points are at the frame's time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fsi {

struct PointField {
  std::string name;
  int components = 1;        // 1 (scalar) or 3 (vector)
  std::vector<double> data;  // n * components values, interleaved
};

/// The cells of a mesh frame: hexahedra as 8 point indices each, VTK order (docs/CONVENTIONS.md),
/// or (a plane scene, points_per_cell = 4) quadrilaterals of 4, VTK_QUAD order; and fields with
/// one value (or 3) per cell.
struct HexCells {
  std::vector<std::uint32_t> hexahedra;
  std::vector<PointField> fields;
  int points_per_cell = 8;  // 8: XDMF Hexahedron, 4: XDMF Quadrilateral
};

class PointFrameWriter {
 public:
  /// Writes `dir`/`name`.xdmf and the frames `dir`/`frames`NNNNNN.h5, where `frames` defaults to
  /// `name`/frame_ (e.g. particles/frame_000003.h5).
  PointFrameWriter(const std::string& dir, const std::string& name, std::string frames = "");
  /// Continues the frames of a restarted run: `state` is what state() returned when its
  /// checkpoint was written. The index lists those frames again (frames written after the
  /// checkpoint are dropped and their files overwritten as the run redoes them).
  PointFrameWriter(const std::string& dir, const std::string& name, std::string frames,
                   const std::string& state);
  /// The frames written so far (times and layouts), as text for a checkpoint.
  std::string state() const;
  /// A point cloud: positions n * 3 interleaved (x, y, z), one vertex cell per point.
  void write(double t, const std::vector<double>& positions, const std::vector<PointField>& fields);
  /// A hexahedral (or quadrilateral) mesh on the points (node fields in `fields`, cell fields in
  /// `cells.fields`).
  void write(double t, const std::vector<double>& positions, const std::vector<PointField>& fields,
             const HexCells& cells);
  int frames() const { return static_cast<int>(frames_.size()); }

 private:
  struct Frame {
    double time;
    std::size_t points, cells;  // cells == 0: a point cloud
    int points_per_cell = 8;    // of the cells: 8 hexahedra, 4 quadrilaterals
    std::vector<std::pair<std::string, int>> point_fields, cell_fields;
  };
  void write_frame(double t, const std::vector<double>& positions,
                   const std::vector<PointField>& fields, const HexCells* cells);
  void write_index() const;
  std::string dir_, name_, frames_stem_;
  std::vector<Frame> frames_;
};

}  // namespace fsi
