// The deal.II side of the solver behind a deal.II-free header: mesh generation or reading
// (GridGenerator / GridIn), the Lagrange finite element FE_Q(1 or 2), node numbering, the
// precomputation of shape gradients and weights into FeMesh, point location for watch points,
// and HDF5 + XDMF frames (fsi::PointFrameWriter). Only discretization.cc includes deal.II.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "structure_fem/fe_mesh.hpp"

namespace fsi::fem {

struct GeometrySpec {
  enum class Kind { box, mesh_file };
  Kind kind = Kind::box;
  // 3: hexahedra; 2: plane strain, quadrilaterals in the x-z plane (the y entries of origin,
  // size and cells below are then 0, 1 m of depth and 1, unused by the mesh).
  int dim = 3;
  // box: [origin, origin + size] split into cells[0] x cells[1] x cells[2] hexahedra; its faces
  // get boundary ids 0..5 = x-, x+, y-, y+, z-, z+ (2D: the edges x-, x+, z-, z+ = 0, 1, 4, 5,
  // so that a face's name means the same in both dimensions).
  std::array<double, 3> origin{{0, 0, 0}};
  std::array<double, 3> size{{1, 1, 1}};
  std::array<int, 3> cells{{1, 1, 1}};
  // mesh file: Gmsh .msh or Abaqus .inp (hexahedra; boundary ids from physical tags), scaled.
  // 2D: quadrilaterals, the file's (x, y) read as (x, z).
  std::string mesh_file;
  double scale = 1.0;
  int degree = 1;  // element order
};

/// A point inside the body as a combination of the nodes of the cell that contains it.
struct PointLocation {
  std::size_t cell = 0;
  std::vector<std::uint32_t> nodes;
  std::vector<double> weights;  // shape function values at the point (sum 1)
};

class Discretization {
 public:
  /// Throws InputError for a missing or unreadable mesh file, or a mesh deal.II rejects.
  explicit Discretization(const GeometrySpec& spec);
  ~Discretization();
  Discretization(const Discretization&) = delete;
  Discretization& operator=(const Discretization&) = delete;

  const FeMesh& mesh() const;
  /// The boundary ids present on the mesh surface, sorted.
  std::vector<int> boundary_ids() const;
  /// Throws InputError when p lies outside the (reference) body (2D: p's y is not looked at).
  PointLocation locate(const std::array<double, 3>& p) const;

  /// Writes dir/frames/<stem>_<index>.h5 and (re)writes dir/<stem>.xdmf listing every frame so
  /// far (docs/output.md): the deformed nodes, each once, with hexahedra on them (a Q2 cell as
  /// its 8 sub-cells; 2D: quadrilaterals in the x-z plane, a Q2 cell as 4), displacement and
  /// velocity per node and the von Mises stress per cell.
  void write_frame(const std::string& dir, const std::string& stem, double time, const double* u,
                   const double* v, const double* von_mises);
  /// The frames written so far (PointFrameWriter::state(); "" before the first), and the
  /// writer of a restarted run continuing them (checkpoints).
  std::string frames_state() const;
  void resume_frames(const std::string& dir, const std::string& stem, const std::string& state);

 private:
  struct Impl;
  template <int dim>
  struct ImplDim;
  std::unique_ptr<Impl> impl_;
};

/// MPI (and deal.II's thread limit) for the process lifetime: one per program, in main().
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fsi::fem
