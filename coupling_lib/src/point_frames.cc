#include "fsi/point_frames.hpp"

#include <hdf5.h>

#include <cstdio>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace fsi {

namespace {
std::string frame_file(const std::string& name, int i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/frame_%06d.h5", i);
  return name + buf;
}

void write_dataset(hid_t file, const std::string& name, const std::vector<double>& data,
                   std::size_t rows, int cols) {
  hsize_t dims[2] = {rows, static_cast<hsize_t>(cols)};
  hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  hid_t set = H5Dcreate2(file, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT);
  herr_t st = set < 0 ? -1
                      : H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                 data.empty() ? nullptr : data.data());
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (st < 0) throw RunError("HDF5: cannot write dataset " + name);
}
}  // namespace

PointFrameWriter::PointFrameWriter(const std::string& dir, const std::string& name)
    : dir_(dir), name_(name) {
  make_output_dir(dir + "/" + name);
  write_index();
}

void PointFrameWriter::write(double t, const std::vector<double>& positions,
                             const std::vector<PointField>& fields) {
  const std::size_t n = positions.size() / 3;
  const int index = frames();
  const std::string path = dir_ + "/" + frame_file(name_, index);
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw RunError(path + ": cannot create HDF5 file");
  std::vector<std::pair<std::string, int>> layout;
  try {
    write_dataset(file, "/position", positions, n, 3);
    for (const auto& f : fields) {
      if (f.data.size() != n * static_cast<std::size_t>(f.components))
        throw RunError("field " + f.name + " has the wrong size");
      write_dataset(file, "/" + f.name, f.data, n, f.components);
      layout.emplace_back(f.name, f.components);
    }
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  times_.push_back(t);
  counts_.push_back(n);
  layouts_.push_back(layout);
  write_index();
}

void PointFrameWriter::write_index() const {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"" << name_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i = 0; i < times_.size(); ++i) {
    const std::string file = frame_file(name_, static_cast<int>(i));
    const std::size_t n = counts_[i];
    x << "   <Grid Name=\"frame" << i << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << times_[i] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n"
      << "     <DataItem Dimensions=\"" << n << " 3\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << file << ":/position</DataItem>\n    </Geometry>\n";
    for (const auto& [fname, comps] : layouts_[i]) {
      x << "    <Attribute Name=\"" << fname << "\" AttributeType=\""
        << (comps == 3 ? "Vector" : "Scalar") << "\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << n << (comps == 3 ? " 3" : "")
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << fname
        << "</DataItem>\n    </Attribute>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_file_atomic(dir_ + "/" + name_ + ".xdmf", x.str());
}

}  // namespace fsi
