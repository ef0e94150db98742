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
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "fsi/error.hpp"
#include "fsi/point_frames.hpp"

namespace fsi::fem {

using namespace dealii;

namespace {
// deal.II numbers a cell's vertices lexicographically (x fastest); VTK goes round the bottom
// face counter-clockwise, then the top face (docs/CONVENTIONS.md "Interface layout"). A
// quadrilateral's four: (0,0), (1,0), (1,1), (0,1), counter-clockwise in the x-z plane seen
// from -y (x to the right, z up), the VTK_QUAD order.
constexpr unsigned kVtkFromLexicographic[8] = {0, 1, 3, 2, 4, 5, 7, 6};
// A quadrilateral face's vertices 0,1,2,3 lie at (0,0),(1,0),(0,1),(1,1): cyclic order 0,1,3,2.
// (A 2D cell's face is a segment of two vertices, in order.)
constexpr unsigned kFaceCyclic[4] = {0, 1, 3, 2};

// The global axis of deal.II coordinate k: 3D x, y, z; plane strain (x-z plane) x, z.
constexpr int global_axis(int dim, int k) { return dim == 3 ? k : 2 * k; }

template <int dim>
Point<dim> to_point(const std::array<double, 3>& p) {
  Point<dim> q;
  for (int k = 0; k < dim; ++k) q[k] = p[global_axis(dim, k)];
  return q;
}

// deal.II's exception texts span many lines: keep the informative one.
// deal.II's message without its frame: the "Additional information" part, up to the stack
// trace it appends, on one line with its runs of blanks made one (a user reads what is wrong
// with the file, not where in GridIn it was found).
std::string one_line(const std::exception& e) {
  std::string what = e.what();
  auto pos = what.find("Additional information:");
  if (pos != std::string::npos) what = what.substr(pos + 23);
  pos = what.find("Stacktrace:");
  if (pos != std::string::npos) what = what.substr(0, pos);
  std::string out;
  for (char c : what) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  if (out.size() > 300) out = out.substr(0, 297) + "...";
  return out;
}
}  // namespace

// What both dimensions share: the plain-array mesh and the frame writer. The deal.II objects
// live in ImplDim<dim>, one code path for the hexahedra and the plane-strain quadrilaterals.
struct Discretization::Impl {
  GeometrySpec spec;
  FeMesh mesh;
  // Output (built on the first frame): each node once, so that neighbouring cells share their
  // points (ParaView then draws the body's surface, not every internal face), and the linear
  // cells on them: a Q1 cell itself, a Q2 cell split into its 2^dim sub-cells.
  std::vector<std::uint32_t> out_cells;
  std::size_t out_cells_per_cell = 0;
  std::unique_ptr<PointFrameWriter> writer;
  std::string writer_key;

  virtual ~Impl() = default;
  virtual void build_output() = 0;
  virtual PointLocation locate(const std::array<double, 3>& p) const = 0;
};

template <int dim>
struct Discretization::ImplDim final : Discretization::Impl {
  Triangulation<dim> tria;
  MappingQ<dim> mapping{1};
  std::unique_ptr<FE_Q<dim>> fe;
  DoFHandler<dim> dofs;

  explicit ImplDim(const GeometrySpec& s) {
    spec = s;
    build_triangulation();
    build_fe_mesh();
  }

  void build_triangulation() {
    if (spec.kind == GeometrySpec::Kind::box) {
      std::array<double, 3> hi;
      for (int d = 0; d < 3; ++d) hi[d] = spec.origin[d] + spec.size[d];
      std::vector<unsigned> reps(dim);
      for (int k = 0; k < dim; ++k) reps[k] = unsigned(spec.cells[global_axis(dim, k)]);
      // colorize: boundary ids 0..2 dim-1 on the faces x-, x+, y-, y+, z-, z+ (2D: x-, x+,
      // then the two z faces, renumbered 4, 5 below so that "z-" is id 4 in both dimensions).
      GridGenerator::subdivided_hyper_rectangle(tria, reps, to_point<dim>(spec.origin),
                                                to_point<dim>(hi), true);
      if (dim == 2)
        for (const auto& cell : tria.active_cell_iterators())
          for (const unsigned f : cell->face_indices())
            if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() >= 2)
              cell->face(f)->set_boundary_id(cell->face(f)->boundary_id() + 2);
      return;
    }
    const std::string& file = spec.mesh_file;
    if (!std::filesystem::exists(file)) throw InputError(file + ": mesh file does not exist");
    if (!std::filesystem::is_regular_file(file))
      throw InputError(file + ": not a regular file (give the mesh file itself)");
    std::ifstream in(file);
    if (!in) throw InputError(file + ": cannot open mesh file");
    const std::string ext = std::filesystem::path(file).extension().string();
    GridIn<dim> grid_in;
    grid_in.attach_triangulation(tria);
    // GridIn prints what went wrong inside its Abaqus conversion to std::cerr (a deal.II
    // exception with its stack trace) before it throws: kept here, its reason joins the line.
    std::ostringstream told;
    struct Restore {
      std::streambuf* old;
      ~Restore() { std::cerr.rdbuf(old); }
    } restore{std::cerr.rdbuf(told.rdbuf())};
    if (ext == ".msh") {
      // deal.II's Gmsh reader loops without end on a file cut off inside its node or element
      // block (seen: 12 GB and no answer to SIGTERM): the blocks must be closed before it reads.
      std::ostringstream text;
      text << in.rdbuf();
      const std::string t = text.str();
      for (const char* end : {"$EndNodes", "$EndElements"})
        if (t.find(end) == std::string::npos)
          throw InputError(file + ": cannot read mesh: no " + end +
                           " (a Gmsh file cut off, or not a Gmsh file)");
      in.clear();
      in.seekg(0);
    }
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
      std::string why = one_line(e);
      const std::string inner = told.str();
      if (inner.find("Additional information:") != std::string::npos)
        why += " (" + one_line(std::runtime_error(inner)) + ")";
      throw InputError(file + ": cannot read mesh: " + why);
    }
    if (tria.n_active_cells() == 0)
      throw InputError(file +
                       (dim == 3 ? ": mesh has no hexahedra" : ": mesh has no quadrilaterals"));
    if (spec.scale != 1.0) GridTools::scale(spec.scale, tria);
  }

  void build_fe_mesh() {
    fe = std::make_unique<FE_Q<dim>>(spec.degree);
    dofs.reinit(tria);
    dofs.distribute_dofs(*fe);
    // Bandwidth-reducing order: neighbouring nodes are close in memory (cache) and the Newton
    // matrix has a narrow profile.
    DoFRenumbering::Cuthill_McKee(dofs);

    FeMesh& m = mesh;
    m.dim = dim;
    m.degree = spec.degree;
    m.n_nodes = dofs.n_dofs();
    m.n_cells = tria.n_active_cells();
    m.nodes_per_cell = int(fe->n_dofs_per_cell());
    const QGauss<dim> quad(spec.degree + 1);
    m.qp_per_cell = int(quad.size());
    const int ncorner = m.corners_per_cell();

    std::vector<Point<dim>> support(m.n_nodes);
    DoFTools::map_dofs_to_support_points(mapping, dofs, support);
    m.X.assign(3 * m.n_nodes, 0.0);  // 2D: y = 0, the plane of the scene
    for (std::size_t n = 0; n < m.n_nodes; ++n)
      for (int k = 0; k < dim; ++k) m.X[3 * n + global_axis(dim, k)] = support[n][k];

    const int npc = m.nodes_per_cell, nq = m.qp_per_cell;
    m.cell_nodes.resize(m.n_cells * npc);
    m.cell_corners.resize(m.n_cells * ncorner);
    m.grad.assign(m.n_cells * nq * npc * 3, 0.0);  // 2D: the y components stay zero
    m.JxW.resize(m.n_cells * nq);
    m.node_volume.assign(m.n_nodes, 0.0);
    m.min_vertex_distance = std::numeric_limits<double>::max();

    FEValues<dim> fev(mapping, *fe, quad, update_values | update_gradients | update_JxW_values);
    const QGauss<dim - 1> face_quad(spec.degree + 1);
    FEFaceValues<dim> ffv(mapping, *fe, face_quad, update_values | update_JxW_values);
    std::vector<types::global_dof_index> idx(npc);
    for (const auto& cell : dofs.active_cell_iterators()) {
      const std::size_t c = cell->active_cell_index();
      fev.reinit(cell);
      cell->get_dof_indices(idx);
      for (int a = 0; a < npc; ++a) m.cell_nodes[c * npc + a] = std::uint32_t(idx[a]);
      for (int k = 0; k < ncorner; ++k)
        m.cell_corners[c * ncorner + k] =
            std::uint32_t(cell->vertex_dof_index(kVtkFromLexicographic[k], 0));
      m.min_vertex_distance = std::min(m.min_vertex_distance, cell->minimum_vertex_distance());
      for (int q = 0; q < nq; ++q) {
        const double jxw = fev.JxW(q);
        if (!(jxw > 0))
          throw InputError("mesh cell " + std::to_string(c) + " is inverted or degenerate");
        m.JxW[c * nq + q] = jxw;
        for (int a = 0; a < npc; ++a) {
          const Tensor<1, dim> g = fev.shape_grad(a, q);
          for (int k = 0; k < dim; ++k)
            m.grad[((c * nq + q) * 3 + global_axis(dim, k)) * npc + a] = g[k];
          // Row-sum lumping: sum_b M_ab = integral of N_a (the N_b sum to one).
          m.node_volume[idx[a]] += fev.shape_value(a, q) * jxw;
        }
      }
      for (const unsigned f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary()) continue;
        BoundaryFace bf;
        bf.boundary_id = int(cell->face(f)->boundary_id());
        bf.n_corners = dim == 3 ? 4 : 2;
        for (int k = 0; k < bf.n_corners; ++k)
          bf.corners[k] =
              std::uint32_t(cell->face(f)->vertex_dof_index(dim == 3 ? kFaceCyclic[k] : k, 0));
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

  void build_output() override {
    // FE_Q numbers a cell's nodes hierarchically (vertices, then edges, faces, interior);
    // h[lexicographic index] is the hierarchic one, lexicographic = i + (p+1) (j + (p+1) k).
    const unsigned p = unsigned(spec.degree), q = p + 1;
    const std::vector<unsigned> h = FETools::lexicographic_to_hierarchic_numbering<dim>(p);
    // VTK's hexahedron: the bottom face counter-clockwise, then the top one; VTK's
    // quadrilateral: the bottom face's four.
    constexpr unsigned corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                       {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const unsigned ncorner = dim == 3 ? 8 : 4, pk = dim == 3 ? p : 1;
    out_cells_per_cell = std::size_t(p) * p * pk;
    out_cells.clear();
    out_cells.reserve(mesh.n_cells * out_cells_per_cell * ncorner);
    std::vector<types::global_dof_index> idx(fe->n_dofs_per_cell());
    for (const auto& cell : dofs.active_cell_iterators()) {
      cell->get_dof_indices(idx);
      for (unsigned k = 0; k < pk; ++k)
        for (unsigned j = 0; j < p; ++j)
          for (unsigned i = 0; i < p; ++i)
            for (unsigned c = 0; c < ncorner; ++c)
              out_cells.push_back(std::uint32_t(
                  idx[h[(i + corner[c][0]) + q * ((j + corner[c][1]) + q * (k + corner[c][2]))]]));
    }
  }

  PointLocation locate(const std::array<double, 3>& p) const override {
    const Point<dim> pt = to_point<dim>(p);
    std::pair<typename DoFHandler<dim>::active_cell_iterator, Point<dim>> found;
    bool ok = true;
    try {
      found = GridTools::find_active_cell_around_point(mapping, dofs, pt);
      ok = found.first.state() == IteratorState::valid;
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok)
      throw InputError("point (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " +
                       std::to_string(p[2]) + ") lies outside the body");
    PointLocation loc;
    loc.cell = found.first->active_cell_index();
    std::vector<types::global_dof_index> idx(fe->n_dofs_per_cell());
    found.first->get_dof_indices(idx);
    const Point<dim> ref = GeometryInfo<dim>::project_to_unit_cell(found.second);
    for (unsigned a = 0; a < idx.size(); ++a) {
      loc.nodes.push_back(std::uint32_t(idx[a]));
      loc.weights.push_back(fe->shape_value(a, ref));
    }
    return loc;
  }
};

Discretization::Discretization(const GeometrySpec& spec) {
  if (spec.degree < 1 || spec.degree > 2)
    throw InputError("element order must be 1 or 2, got " + std::to_string(spec.degree));
  if (spec.dim == 3)
    impl_ = std::make_unique<ImplDim<3>>(spec);
  else if (spec.dim == 2)
    impl_ = std::make_unique<ImplDim<2>>(spec);
  else
    throw InputError("dimension must be 2 or 3, got " + std::to_string(spec.dim));
}

Discretization::~Discretization() = default;

const FeMesh& Discretization::mesh() const { return impl_->mesh; }

std::vector<int> Discretization::boundary_ids() const {
  std::set<int> ids;
  for (const auto& f : impl_->mesh.boundary_faces) ids.insert(f.boundary_id);
  return {ids.begin(), ids.end()};
}

PointLocation Discretization::locate(const std::array<double, 3>& p) const {
  return impl_->locate(p);
}

void Discretization::write_frame(const std::string& dir, const std::string& stem, double time,
                                 const double* u, const double* v, const double* von_mises) {
  Impl& d = *impl_;
  if (d.out_cells.empty()) d.build_output();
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
  HexCells cells{d.out_cells, {{"von_mises", 1, {}}}, m.corners_per_cell()};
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
