// Compiled twice (coupling_lib/CMakeLists.txt): against serial HDF5 for fluid_mps and
// structure_rigid, and against the MPI build of HDF5 that deal.II links for structure_fem; it
// only uses the serial API, which both provide.
#include "fsi/point_frames.hpp"

#include <hdf5.h>

#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace fsi {

namespace {
std::string frame_file(const std::string& stem, int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.h5", i);
  return stem + buf;
}

// 12 significant digits: the launcher's scene index pairs the fluid's and the structure's frames
// by these times (coupling_lib/launcher/scene_index.cc), and both sides print the same clock.
std::string time_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", t);
  return buf;
}

void write_dataset(hid_t file, const std::string& name, hid_t type, const void* data,
                   std::size_t rows, int cols) {
  hsize_t dims[2] = {rows, static_cast<hsize_t>(cols)};
  hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  hid_t set = H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (st < 0) throw RunError("HDF5: cannot write dataset " + name);
}

void write_fields(hid_t file, const std::vector<PointField>& fields, std::size_t n,
                  const char* what, std::vector<std::pair<std::string, int>>& layout) {
  for (const auto& f : fields) {
    if (f.components != 1 && f.components != 3)
      throw RunError("field " + f.name + ": " + std::to_string(f.components) +
                     " components (1 or 3)");
    if (f.data.size() != n * static_cast<std::size_t>(f.components))
      throw RunError("field " + f.name + " has " + std::to_string(f.data.size()) + " values for " +
                     std::to_string(n) + " " + what);
    write_dataset(file, "/" + f.name, H5T_NATIVE_DOUBLE, f.data.data(), n, f.components);
    layout.emplace_back(f.name, f.components);
  }
}

void attribute(std::ostringstream& x, const std::string& file, const std::string& name, int comps,
               std::size_t n, const char* center) {
  x << "    <Attribute Name=\"" << name << "\" AttributeType=\""
    << (comps == 3 ? "Vector" : "Scalar") << "\" Center=\"" << center << "\">\n"
    << "     <DataItem Dimensions=\"" << n << (comps == 3 ? " 3" : "")
    << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << name
    << "</DataItem>\n    </Attribute>\n";
}
}  // namespace

PointFrameWriter::PointFrameWriter(const std::string& dir, const std::string& name,
                                   std::string frames)
    : dir_(dir), name_(name), frames_stem_(frames.empty() ? name + "/frame_" : std::move(frames)) {
  const auto slash = frames_stem_.find_last_of('/');
  make_output_dir(slash == std::string::npos ? dir : dir + "/" + frames_stem_.substr(0, slash));
  write_index();
}

PointFrameWriter::PointFrameWriter(const std::string& dir, const std::string& name,
                                   std::string frames, const std::string& state)
    : dir_(dir), name_(name), frames_stem_(frames.empty() ? name + "/frame_" : std::move(frames)) {
  // The text of state(): "frames N", then per frame "time points cells np (name comps)* nc
  // (name comps)*" (field names have no blanks); cells of quadrilaterals as "cells:4".
  const auto slash = frames_stem_.find_last_of('/');
  make_output_dir(slash == std::string::npos ? dir : dir + "/" + frames_stem_.substr(0, slash));
  std::istringstream in(state);
  std::string word;
  std::size_t count = 0;
  if (!(in >> word >> count) || word != "frames")
    throw InputError("checkpoint: bad frame index state of " + name);
  for (std::size_t i = 0; i < count; ++i) {
    Frame f{};
    std::size_t np = 0, nc = 0;
    std::string t, cells;
    if (!(in >> t >> f.points >> cells >> np))
      throw InputError("checkpoint: bad frame index state of " + name);
    f.time = std::strtod(t.c_str(), nullptr);
    char* rest = nullptr;
    f.cells = std::strtoull(cells.c_str(), &rest, 10);
    f.points_per_cell = *rest == ':' ? int(std::strtol(rest + 1, nullptr, 10)) : 8;
    if (f.points_per_cell != 8 && f.points_per_cell != 4)
      throw InputError("checkpoint: bad frame index state of " + name);
    for (std::size_t k = 0; k < np; ++k) {
      std::pair<std::string, int> fl;
      in >> fl.first >> fl.second;
      f.point_fields.push_back(fl);
    }
    in >> nc;
    for (std::size_t k = 0; k < nc; ++k) {
      std::pair<std::string, int> fl;
      in >> fl.first >> fl.second;
      f.cell_fields.push_back(fl);
    }
    if (!in) throw InputError("checkpoint: bad frame index state of " + name);
    frames_.push_back(std::move(f));
  }
  write_index();
}

std::string PointFrameWriter::state() const {
  std::ostringstream out;
  out << "frames " << frames_.size() << "\n";
  char buf[40];
  for (const auto& f : frames_) {
    std::snprintf(buf, sizeof buf, "%a", f.time);  // exact: the next frame's replace test
    out << buf << " " << f.points << " " << f.cells
        << (f.points_per_cell == 8 ? "" : ":" + std::to_string(f.points_per_cell)) << " "
        << f.point_fields.size();
    for (const auto& [n, c] : f.point_fields) out << " " << n << " " << c;
    out << " " << f.cell_fields.size();
    for (const auto& [n, c] : f.cell_fields) out << " " << n << " " << c;
    out << "\n";
  }
  return out.str();
}

void PointFrameWriter::write(double t, const std::vector<double>& positions,
                             const std::vector<PointField>& fields) {
  write_frame(t, positions, fields, nullptr);
}

void PointFrameWriter::write(double t, const std::vector<double>& positions,
                             const std::vector<PointField>& fields, const HexCells& cells) {
  write_frame(t, positions, fields, &cells);
}

void PointFrameWriter::write_frame(double t, const std::vector<double>& positions,
                                   const std::vector<PointField>& fields, const HexCells* cells) {
  if (positions.size() % 3 != 0) throw RunError("positions: not 3 values per point");
  const std::size_t n = positions.size() / 3;
  Frame fr{t, n, 0, 8, {}, {}};
  std::vector<std::uint32_t> connectivity;
  if (cells) {
    const int ppc = cells->points_per_cell;
    if (ppc != 8 && ppc != 4) throw RunError("cells: 8 (hexahedra) or 4 points per cell");
    if (cells->hexahedra.size() % ppc != 0)
      throw RunError("cells: not " + std::to_string(ppc) + " points per cell");
    for (const auto p : cells->hexahedra)
      if (p >= n) throw RunError("cells: point " + std::to_string(p) + " of " + std::to_string(n));
    fr.cells = cells->hexahedra.size() / ppc;
    fr.points_per_cell = ppc;
  } else {
    connectivity.resize(n);
    std::iota(connectivity.begin(), connectivity.end(), 0u);
  }
  // A second frame at the time of the last one (a solver's final frame right after a regular
  // one) replaces it: two grids at one time make Xdmf3ReaderS return an empty dataset there.
  const bool replace = !frames_.empty() && frames_.back().time == t;
  const int index = replace ? frames() - 1 : frames();
  const std::string path = dir_ + "/" + frame_file(frames_stem_, index);
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw RunError(path + ": cannot create HDF5 file");
  try {
    write_dataset(file, "/position", H5T_NATIVE_DOUBLE, positions.data(), n, 3);
    if (cells) {
      write_dataset(file, fr.points_per_cell == 8 ? "/hexahedra" : "/quadrilaterals",
                    H5T_NATIVE_UINT32, cells->hexahedra.data(), fr.cells, fr.points_per_cell);
      write_fields(file, cells->fields, fr.cells, "cells", fr.cell_fields);
    } else {
      write_dataset(file, "/connectivity", H5T_NATIVE_UINT32, connectivity.data(), n, 1);
    }
    write_fields(file, fields, n, "points", fr.point_fields);
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  if (H5Fclose(file) < 0) throw RunError(path + ": cannot close HDF5 file");
  if (replace)
    frames_.back() = std::move(fr);
  else
    frames_.push_back(std::move(fr));
  write_index();
}

void PointFrameWriter::write_index() const {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"" << name_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const Frame& f = frames_[i];
    // Paths relative to the index: the folder can be moved or copied whole.
    const std::string file = frame_file(frames_stem_, static_cast<int>(i));
    const std::size_t n = f.points;
    x << "   <Grid Name=\"" << name_ << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_text(f.time) << "\"/>\n";
    const bool hex = f.points_per_cell == 8;
    if (f.cells > 0)
      x << "    <Topology TopologyType=\"" << (hex ? "Hexahedron" : "Quadrilateral")
        << "\" NumberOfElements=\"" << f.cells << "\">\n"
        << "     <DataItem Dimensions=\"" << f.cells << " " << f.points_per_cell
        << "\" NumberType=\"UInt\" Precision=\"4\" "
        << "Format=\"HDF\">" << file << (hex ? ":/hexahedra" : ":/quadrilaterals")
        << "</DataItem>\n    </Topology>\n";
    else
      x << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\">\n"
        << "     <DataItem Dimensions=\"" << n << "\" NumberType=\"UInt\" Precision=\"4\" "
        << "Format=\"HDF\">" << file << ":/connectivity</DataItem>\n    </Topology>\n";
    x << "    <Geometry GeometryType=\"XYZ\">\n"
      << "     <DataItem Dimensions=\"" << n << " 3\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << file << ":/position</DataItem>\n    </Geometry>\n";
    for (const auto& [fname, comps] : f.point_fields) attribute(x, file, fname, comps, n, "Node");
    for (const auto& [fname, comps] : f.cell_fields)
      attribute(x, file, fname, comps, f.cells, "Cell");
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_file_atomic(dir_ + "/" + name_ + ".xdmf", x.str());
}

}  // namespace fsi
