// deal.II: the only translation unit of the solver that includes it (see discretization.hpp).
#include "structure_fem/discretization.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "fsi/error.hpp"
#include "fsi/point_frames.hpp"

namespace fsi::fem {

using namespace dealii;

namespace {
// deal.II numbers hexahedron vertices lexicographically (x fastest); VTK goes round the bottom
// face counter-clockwise, then the top face (docs/CONVENTIONS.md "Interface layout").
constexpr unsigned kVtkFromLexicographic[8] = {0, 1, 3, 2, 4, 5, 7, 6};
// A quadrilateral face's vertices 0,1,2,3 lie at (0,0),(1,0),(0,1),(1,1): cyclic order 0,1,3,2.
constexpr unsigned kFaceCyclic[4] = {0, 1, 3, 2};
}  // namespace

struct Discretization::Impl {
  GeometrySpec spec;
  Triangulation<3> tria;
  MappingQ<3> mapping{1};
  std::unique_ptr<FE_Q<3>> fe;
  DoFHandler<3> dofs;
  FeMesh mesh;
  // Output (built on the first frame): each node once, so that neighbouring cells share their
  // points (ParaView then draws the body's surface, not every internal face), and the linear
  // hexahedra on them: a Q1 cell itself, a Q2 cell split into its 8 sub-cells.
  std::vector<std::uint32_t> out_hexahedra;
  std::size_t out_cells_per_cell = 0;
  std::unique_ptr<PointFrameWriter> writer;
  std::string writer_key;

  void build_triangulation() {
    if (spec.kind == GeometrySpec::Kind::box) {
      const Point<3> p1(spec.origin[0], spec.origin[1], spec.origin[2]);
      const Point<3> p2(spec.origin[0] + spec.size[0], spec.origin[1] + spec.size[1],
                        spec.origin[2] + spec.size[2]);
      const std::vector<unsigned> reps = {unsigned(spec.cells[0]), unsigned(spec.cells[1]),
                                          unsigned(spec.cells[2])};
      // colorize: boundary ids 0..5 on the faces x-, x+, y-, y+, z-, z+.
      GridGenerator::subdivided_hyper_rectangle(tria, reps, p1, p2, true);
      return;
    }
    const std::string& file = spec.mesh_file;
    if (!std::filesystem::exists(file)) throw InputError(file + ": mesh file does not exist");
    std::ifstream in(file);
    if (!in) throw InputError(file + ": cannot open mesh file");
    const std::string ext = std::filesystem::path(file).extension().string();
    GridIn<3> grid_in;
    grid_in.attach_triangulation(tria);
    try {
      if (ext == ".msh")
        grid_in.read_msh(in);
      else if (ext == ".inp")
        grid_in.read_abaqus(in);
      else
        throw InputError(file + ": unknown mesh format '" + ext +
                         "' (use Gmsh .msh or Abaqus .inp)");
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      std::string what = e.what();
      // deal.II's messages span many lines: keep the informative one.
      auto pos = what.find("Additional information:");
      if (pos != std::string::npos) what = what.substr(pos + 23);
      what.erase(std::remove(what.begin(), what.end(), '\n'), what.end());
      throw InputError(file + ": cannot read mesh: " + what);
    }
    if (tria.n_active_cells() == 0) throw InputError(file + ": mesh has no hexahedra");
    if (spec.scale != 1.0) GridTools::scale(spec.scale, tria);
  }

  void build_fe_mesh() {
    fe = std::make_unique<FE_Q<3>>(spec.degree);
    dofs.reinit(tria);
    dofs.distribute_dofs(*fe);
    // Bandwidth-reducing order: neighbouring nodes are close in memory (cache) and the Newton
    // matrix has a narrow profile.
    DoFRenumbering::Cuthill_McKee(dofs);

    FeMesh& m = mesh;
    m.degree = spec.degree;
    m.n_nodes = dofs.n_dofs();
    m.n_cells = tria.n_active_cells();
    m.nodes_per_cell = int(fe->n_dofs_per_cell());
    const QGauss<3> quad(spec.degree + 1);
    m.qp_per_cell = int(quad.size());

    std::vector<Point<3>> support(m.n_nodes);
    DoFTools::map_dofs_to_support_points(mapping, dofs, support);
    m.X.resize(3 * m.n_nodes);
    for (std::size_t n = 0; n < m.n_nodes; ++n)
      for (int d = 0; d < 3; ++d) m.X[3 * n + d] = support[n][d];

    const int npc = m.nodes_per_cell, nq = m.qp_per_cell;
    m.cell_nodes.resize(m.n_cells * npc);
    m.cell_corners.resize(m.n_cells * 8);
    m.grad.resize(m.n_cells * nq * npc * 3);
    m.JxW.resize(m.n_cells * nq);
    m.node_volume.assign(m.n_nodes, 0.0);
    m.min_vertex_distance = std::numeric_limits<double>::max();

    FEValues<3> fev(mapping, *fe, quad, update_values | update_gradients | update_JxW_values);
    const QGauss<2> face_quad(spec.degree + 1);
    FEFaceValues<3> ffv(mapping, *fe, face_quad, update_values | update_JxW_values);
    std::vector<types::global_dof_index> idx(npc);
    for (const auto& cell : dofs.active_cell_iterators()) {
      const std::size_t c = cell->active_cell_index();
      fev.reinit(cell);
      cell->get_dof_indices(idx);
      for (int a = 0; a < npc; ++a) m.cell_nodes[c * npc + a] = std::uint32_t(idx[a]);
      for (int k = 0; k < 8; ++k)
        m.cell_corners[c * 8 + k] =
            std::uint32_t(cell->vertex_dof_index(kVtkFromLexicographic[k], 0));
      m.min_vertex_distance = std::min(m.min_vertex_distance, cell->minimum_vertex_distance());
      for (int q = 0; q < nq; ++q) {
        const double jxw = fev.JxW(q);
        if (!(jxw > 0))
          throw InputError("mesh cell " + std::to_string(c) + " is inverted or degenerate");
        m.JxW[c * nq + q] = jxw;
        for (int a = 0; a < npc; ++a) {
          const Tensor<1, 3> g = fev.shape_grad(a, q);
          for (int d = 0; d < 3; ++d) m.grad[((c * nq + q) * 3 + d) * npc + a] = g[d];
          // Row-sum lumping: sum_b M_ab = integral of N_a (the N_b sum to one).
          m.node_volume[idx[a]] += fev.shape_value(a, q) * jxw;
        }
      }
      for (const unsigned f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary()) continue;
        BoundaryFace bf;
        bf.boundary_id = int(cell->face(f)->boundary_id());
        for (int k = 0; k < 4; ++k)
          bf.corners[k] = std::uint32_t(cell->face(f)->vertex_dof_index(kFaceCyclic[k], 0));
        ffv.reinit(cell, f);
        for (int a = 0; a < npc; ++a) {
          if (!fe->has_support_on_face(a, f)) continue;
          double w = 0;
          for (unsigned q = 0; q < face_quad.size(); ++q) w += ffv.shape_value(a, q) * ffv.JxW(q);
          bf.nodes.push_back(std::uint32_t(idx[a]));
          bf.weights.push_back(w);
        }
        m.boundary_faces.push_back(std::move(bf));
      }
    }
    for (std::size_t n = 0; n < m.n_nodes; ++n)
      if (!(m.node_volume[n] > 0))
        throw RunError("lumped mass of node " + std::to_string(n) + " is not positive");
  }

  void build_output() {
    // FE_Q numbers a cell's nodes hierarchically (vertices, then edges, faces, interior);
    // h[lexicographic index] is the hierarchic one, lexicographic = i + (p+1) (j + (p+1) k).
    const unsigned p = unsigned(spec.degree), q = p + 1;
    const std::vector<unsigned> h = FETools::lexicographic_to_hierarchic_numbering<3>(p);
    // VTK's hexahedron: the bottom face counter-clockwise, then the top one.
    constexpr unsigned corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                       {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    out_cells_per_cell = std::size_t(p) * p * p;
    out_hexahedra.clear();
    out_hexahedra.reserve(mesh.n_cells * out_cells_per_cell * 8);
    std::vector<types::global_dof_index> idx(fe->n_dofs_per_cell());
    for (const auto& cell : dofs.active_cell_iterators()) {
      cell->get_dof_indices(idx);
      for (unsigned k = 0; k < p; ++k)
        for (unsigned j = 0; j < p; ++j)
          for (unsigned i = 0; i < p; ++i)
            for (const auto& c : corner)
              out_hexahedra.push_back(
                  std::uint32_t(idx[h[(i + c[0]) + q * ((j + c[1]) + q * (k + c[2]))]]));
    }
  }
};

Discretization::Discretization(const GeometrySpec& spec) : impl_(std::make_unique<Impl>()) {
  if (spec.degree < 1 || spec.degree > 2)
    throw InputError("element order must be 1 or 2, got " + std::to_string(spec.degree));
  impl_->spec = spec;
  impl_->build_triangulation();
  impl_->build_fe_mesh();
}

Discretization::~Discretization() = default;

const FeMesh& Discretization::mesh() const { return impl_->mesh; }

std::vector<int> Discretization::boundary_ids() const {
  std::set<int> ids;
  for (const auto& f : impl_->mesh.boundary_faces) ids.insert(f.boundary_id);
  return {ids.begin(), ids.end()};
}

PointLocation Discretization::locate(const std::array<double, 3>& p) const {
  const Point<3> pt(p[0], p[1], p[2]);
  std::pair<DoFHandler<3>::active_cell_iterator, Point<3>> found;
  bool ok = true;
  try {
    found = GridTools::find_active_cell_around_point(impl_->mapping, impl_->dofs, pt);
    ok = found.first.state() == IteratorState::valid;
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok)
    throw InputError("point (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " +
                     std::to_string(p[2]) + ") lies outside the body");
  PointLocation loc;
  loc.cell = found.first->active_cell_index();
  std::vector<types::global_dof_index> idx(impl_->fe->n_dofs_per_cell());
  found.first->get_dof_indices(idx);
  const Point<3> ref = GeometryInfo<3>::project_to_unit_cell(found.second);
  for (unsigned a = 0; a < idx.size(); ++a) {
    loc.nodes.push_back(std::uint32_t(idx[a]));
    loc.weights.push_back(impl_->fe->shape_value(a, ref));
  }
  return loc;
}

void Discretization::write_frame(const std::string& dir, const std::string& stem, double time,
                                 const double* u, const double* v, const double* von_mises) {
  Impl& d = *impl_;
  if (d.out_hexahedra.empty()) d.build_output();
  if (!d.writer || d.writer_key != dir + "/" + stem) {
    d.writer = std::make_unique<PointFrameWriter>(dir, stem, "frames/" + stem + "_");
    d.writer_key = dir + "/" + stem;
  }
  const FeMesh& m = d.mesh;
  // Geometry where the body is now (docs/output.md): x = X + u; u itself as "displacement".
  std::vector<double> x(3 * m.n_nodes);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = m.X[i] + u[i];
  std::vector<PointField> nodal = {{"displacement", 3, std::vector<double>(u, u + x.size())},
                                   {"velocity", 3, std::vector<double>(v, v + x.size())}};
  HexCells cells{d.out_hexahedra, {{"von_mises", 1, {}}}};
  cells.fields[0].data.reserve(m.n_cells * d.out_cells_per_cell);
  for (std::size_t c = 0; c < m.n_cells; ++c)
    cells.fields[0].data.insert(cells.fields[0].data.end(), d.out_cells_per_cell, von_mises[c]);
  d.writer->write(time, x, nodal, cells);
}

std::string Discretization::frames_state() const {
  return impl_->writer ? impl_->writer->state() : std::string();
}

void Discretization::resume_frames(const std::string& dir, const std::string& stem,
                                   const std::string& state) {
  Impl& d = *impl_;
  if (state.empty()) return;  // nothing written yet: the first frame starts the series
  d.writer = std::make_unique<PointFrameWriter>(dir, stem, "frames/" + stem + "_", state);
  d.writer_key = dir + "/" + stem;
}

struct MpiSession::Impl {
  Utilities::MPI::MPI_InitFinalize mpi;
  Impl(int& argc, char**& argv) : mpi(argc, argv, 1) {}
};

MpiSession::MpiSession(int& argc, char**& argv) : impl_(std::make_unique<Impl>(argc, argv)) {}
MpiSession::~MpiSession() = default;

}  // namespace fsi::fem
