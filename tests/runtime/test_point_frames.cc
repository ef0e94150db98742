// PointFrameWriter: frames are real HDF5 that reads back, and the XDMF index names every frame.
#include "fsi/point_frames.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <sstream>

TEST(PointFrames, WritesHdf5ThatReadsBackAndAnXdmfIndex) {
  auto dir = (std::filesystem::temp_directory_path() / "fsi_test_frames").string();
  std::filesystem::remove_all(dir);
  fsi::PointFrameWriter w(dir, "particles");
  std::vector<double> pos = {0, 0, 0, 1, 2, 3};
  w.write(0.0, pos, {{"pressure", 1, {10.0, 20.0}}, {"velocity", 3, {1, 0, 0, 0, 1, 0}}});
  w.write(0.1, pos, {{"pressure", 1, {11.0, 21.0}}, {"velocity", 3, {1, 0, 0, 0, 1, 0}}});
  EXPECT_EQ(w.frames(), 2);

  hid_t f = H5Fopen((dir + "/particles/frame_000001.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hid_t d = H5Dopen2(f, "/pressure", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  double p[2] = {0, 0};
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p);
  H5Dclose(d);
  H5Fclose(f);
  EXPECT_DOUBLE_EQ(p[1], 21.0);

  std::ifstream in(dir + "/particles.xdmf");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string x = ss.str();
  EXPECT_NE(x.find("particles/frame_000001.h5:/velocity"), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"0.1\"/>"), std::string::npos);
  EXPECT_NE(x.find("</Xdmf>"), std::string::npos);
  EXPECT_THROW(w.write(0.2, pos, {{"bad", 1, {1.0}}}), std::exception);
  // A frame at the time of the last one replaces it (ParaView reads nothing at a doubled time).
  w.write(0.1, pos, {{"pressure", 1, {12.0, 22.0}}});
  EXPECT_EQ(w.frames(), 2);
  ss.str("");
  std::ifstream again(dir + "/particles.xdmf");
  ss << again.rdbuf();
  const std::string y = ss.str();
  EXPECT_EQ(y.find("<Time Value=\"0.1\"/>"), y.rfind("<Time Value=\"0.1\"/>"));
  EXPECT_EQ(y.find("particles/frame_000002.h5"), std::string::npos);
  EXPECT_EQ(y.find("particles/frame_000001.h5:/velocity"), std::string::npos);  // the new one
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The value of attribute `key` in the first element `<tag ...>` of `xml` at or after `from`.
std::string xml_attr(const std::string& xml, const std::string& tag, const std::string& key,
                     std::size_t from = 0) {
  const std::size_t t = xml.find("<" + tag + " ", from);
  if (t == std::string::npos) return "";
  const std::size_t end = xml.find('>', t), k = xml.find(" " + key + "=\"", t);
  if (k == std::string::npos || k > end) return "";
  const std::size_t v = k + key.size() + 3;
  return xml.substr(v, xml.find('"', v) - v);
}

// The text of the first <DataItem> after `from`: "file.h5:/dataset".
std::string data_item(const std::string& xml, std::size_t from) {
  const std::size_t a = xml.find('>', xml.find("<DataItem", from)) + 1;
  return xml.substr(a, xml.find('<', a) - a);
}

// An unsigned dataset of an HDF5 file: its dimensions and values (empty when absent).
std::vector<std::uint32_t> read_uints(const std::string& file, const std::string& set,
                                      std::vector<hsize_t>* dims) {
  std::vector<std::uint32_t> v;
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return v;
  if (H5Lexists(f, set.c_str(), H5P_DEFAULT) > 0) {
    hid_t d = H5Dopen2(f, set.c_str(), H5P_DEFAULT);
    hid_t s = H5Dget_space(d);
    dims->assign(H5Sget_simple_extent_ndims(s), 0);
    H5Sget_simple_extent_dims(s, dims->data(), nullptr);
    v.resize(H5Sget_simple_extent_npoints(s));
    H5Dread(d, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return v;
}
}  // namespace

// Issue 19: ParaView's default XDMF reader makes cells only from a topology with connectivity;
// a Polyvertex without one gave 0 cells and an empty view. Each frame must name an array of N
// entries 0..N-1 that exists in its HDF5 file.
TEST(PointFrames, PointCloudHasOneVertexCellPerPointWithConnectivityInTheHdf5File) {
  auto dir = (std::filesystem::temp_directory_path() / "fsi_test_frames_cells").string();
  std::filesystem::remove_all(dir);
  fsi::PointFrameWriter w(dir, "particles");
  const std::size_t n = 5;
  std::vector<double> pos(3 * n);
  for (std::size_t i = 0; i < pos.size(); ++i) pos[i] = 0.1 * double(i);
  w.write(0.0, pos, {{"pressure", 1, std::vector<double>(n, 1.0)}});
  w.write(0.25, pos, {{"pressure", 1, std::vector<double>(n, 2.0)}});

  const std::string x = slurp(dir + "/particles.xdmf");
  // Both frames, under the same grid name.
  const std::size_t g1 = x.find("<Grid Name=\"particles\" GridType=\"Uniform\">");
  ASSERT_NE(g1, std::string::npos) << x;
  ASSERT_NE(x.find("<Grid Name=\"particles\" GridType=\"Uniform\">", g1 + 1), std::string::npos);
  const std::size_t frame1 = x.find("<Time Value=\"0.25\"/>");
  ASSERT_NE(frame1, std::string::npos) << x;
  const std::size_t topo = x.find("<Topology", frame1);
  EXPECT_EQ(xml_attr(x, "Topology", "TopologyType", frame1), "Polyvertex");
  EXPECT_EQ(xml_attr(x, "Topology", "NumberOfElements", frame1), std::to_string(n));
  EXPECT_EQ(xml_attr(x, "Topology", "NodesPerElement", frame1), "1");
  EXPECT_EQ(xml_attr(x, "DataItem", "Dimensions", topo), std::to_string(n));
  const std::string item = data_item(x, topo);
  ASSERT_EQ(item, "particles/frame_000001.h5:/connectivity");
  std::vector<hsize_t> dims;
  const auto conn = read_uints(dir + "/particles/frame_000001.h5", "/connectivity", &dims);
  ASSERT_EQ(conn.size(), n);
  EXPECT_EQ(dims, std::vector<hsize_t>{n});
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(conn[i], i);
}

// A mesh frame: hexahedra in the file, node and cell attributes centred where they belong.
TEST(PointFrames, HexahedralMeshFrameCarriesItsCellsAndCellFields) {
  auto dir = (std::filesystem::temp_directory_path() / "fsi_test_frames_mesh").string();
  std::filesystem::remove_all(dir);
  fsi::PointFrameWriter w(dir, "structure", "frames/structure_");
  // Two unit cubes side by side sharing a face: 12 points, each once.
  std::vector<double> pos;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) pos.insert(pos.end(), {double(x), double(y), double(z)});
  auto p = [](int x, int y, int z) { return std::uint32_t(x + 3 * y + 6 * z); };
  fsi::HexCells cells;
  for (int c = 0; c < 2; ++c)
    cells.hexahedra.insert(cells.hexahedra.end(),
                           {p(c, 0, 0), p(c + 1, 0, 0), p(c + 1, 1, 0), p(c, 1, 0), p(c, 0, 1),
                            p(c + 1, 0, 1), p(c + 1, 1, 1), p(c, 1, 1)});
  cells.fields = {{"von_mises", 1, {1.0, 2.0}}};
  w.write(0.5, pos, {{"displacement", 3, std::vector<double>(pos.size(), 0.0)}}, cells);

  const std::string x = slurp(dir + "/structure.xdmf");
  EXPECT_EQ(xml_attr(x, "Topology", "TopologyType"), "Hexahedron");
  EXPECT_EQ(xml_attr(x, "Topology", "NumberOfElements"), "2");
  EXPECT_EQ(data_item(x, x.find("<Topology")), "frames/structure_000000.h5:/hexahedra");
  EXPECT_NE(x.find("<Attribute Name=\"von_mises\" AttributeType=\"Scalar\" Center=\"Cell\">"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">"),
            std::string::npos);
  std::vector<hsize_t> dims;
  const auto hex = read_uints(dir + "/frames/structure_000000.h5", "/hexahedra", &dims);
  EXPECT_EQ(hex, cells.hexahedra);
  EXPECT_EQ(dims, (std::vector<hsize_t>{2, 8}));
  // A cell that names a point that does not exist is refused before anything is written.
  cells.hexahedra[3] = 12;
  EXPECT_THROW(w.write(0.6, pos, {}, cells), std::exception);
  EXPECT_EQ(w.frames(), 1);
}

TEST(PointFrames, PlaneMeshFrameIsQuadrilateralsAndItsStateResumesAsOne) {
  // A plane scene (dimension = 2): two unit squares in the x-z plane at y = 0, VTK_QUAD order.
  auto dir = (std::filesystem::temp_directory_path() / "fsi_test_frames_quads").string();
  std::filesystem::remove_all(dir);
  std::vector<double> pos;
  for (int z = 0; z < 2; ++z)
    for (int x = 0; x < 3; ++x) pos.insert(pos.end(), {double(x), 0.0, double(z)});
  fsi::HexCells cells{{0, 1, 4, 3, 1, 2, 5, 4}, {{"von_mises", 1, {1.0, 2.0}}}, 4};
  std::string state;
  {
    fsi::PointFrameWriter w(dir, "structure", "frames/structure_");
    w.write(0.5, pos, {}, cells);
    state = w.state();
  }
  std::string x = slurp(dir + "/structure.xdmf");
  EXPECT_EQ(xml_attr(x, "Topology", "TopologyType"), "Quadrilateral");
  EXPECT_EQ(data_item(x, x.find("<Topology")), "frames/structure_000000.h5:/quadrilaterals");
  std::vector<hsize_t> dims;
  EXPECT_EQ(read_uints(dir + "/frames/structure_000000.h5", "/quadrilaterals", &dims),
            cells.hexahedra);
  EXPECT_EQ(dims, (std::vector<hsize_t>{2, 4}));
  // A restart's writer (checkpoint state) lists the frame as quadrilaterals again.
  std::filesystem::remove(dir + "/structure.xdmf");
  fsi::PointFrameWriter r(dir, "structure", "frames/structure_", state);
  EXPECT_EQ(r.frames(), 1);
  EXPECT_EQ(r.state(), state);
  x = slurp(dir + "/structure.xdmf");
  EXPECT_EQ(xml_attr(x, "Topology", "TopologyType"), "Quadrilateral");
  // Three points per cell is neither.
  cells.points_per_cell = 3;
  EXPECT_THROW(r.write(0.6, pos, {}, cells), std::exception);
}
