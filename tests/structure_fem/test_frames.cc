// structure_fem's frames as ParaView reads them (issue 19, docs/output.md): every mesh vertex
// once (the plate once had 8 points per hexahedron, 17,760 for 3,192 vertices, and ParaView drew
// every internal face), hexahedra in VTK order on them, the geometry where the body is and the
// displacement beside it as an attribute.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;

namespace {
const std::string kExe = std::string(FSI_BINARY_DIR) + "/bin/structure_fem";
const std::string kCase = std::string(FSI_SOURCE_DIR) + "/cases/cantilever/cantilever.toml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <class T>
std::vector<T> read_set(const std::string& file, const char* set, hid_t type, hsize_t* rows) {
  std::vector<T> v;
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return v;
  if (H5Lexists(f, set, H5P_DEFAULT) > 0) {
    hid_t d = H5Dopen2(f, set, H5P_DEFAULT), s = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    *rows = dims[0];
    v.resize(H5Sget_simple_extent_npoints(s));
    H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return v;
}

struct Frame {
  hsize_t points = 0, cells = 0;
  std::vector<double> x, u;
  std::vector<std::uint32_t> hex;
};

Frame read_frame(const std::string& h5) {
  Frame fr;
  hsize_t n = 0;
  fr.x = read_set<double>(h5, "/position", H5T_NATIVE_DOUBLE, &fr.points);
  fr.u = read_set<double>(h5, "/displacement", H5T_NATIVE_DOUBLE, &n);
  fr.hex = read_set<std::uint32_t>(h5, "/hexahedra", H5T_NATIVE_UINT32, &fr.cells);
  return fr;
}

// Runs the cantilever (a 0.012 x 0.146 x 0.080 m box clamped at z-, bent by a preload) briefly.
void run_cantilever(const std::string& out, const std::string& sets) {
  fs::remove_all(out);
  fs::create_directories(fs::path(out).parent_path());
  const std::string cmd = kExe + " " + kCase + " --out " + out +
                          " --set end_time=0.002 --set output.interval=0.001 " + sets +
                          " > /dev/null 2> " + out + ".log";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out + ".log");
}

// Checks a frame of an nx x ny x nz box of order p: (p nx + 1)(p ny + 1)(p nz + 1) distinct
// points, p^3 hexahedra per cell, each with positive volume in VTK order, every point used, and
// position - displacement on the box's reference lattice.
void check_box_frame(const Frame& fr, int p, int nx, int ny, int nz) {
  const std::size_t points = std::size_t(p * nx + 1) * (p * ny + 1) * (p * nz + 1);
  ASSERT_EQ(fr.points, points);
  ASSERT_EQ(fr.x.size(), 3 * points);
  ASSERT_EQ(fr.u.size(), 3 * points);
  ASSERT_EQ(fr.cells, std::size_t(nx) * ny * nz * p * p * p);
  std::set<std::tuple<long, long, long>> distinct;
  const double size[3] = {0.012, 0.146, 0.080};
  const int n[3] = {p * nx, p * ny, p * nz};
  double umax = 0;
  for (std::size_t i = 0; i < points; ++i) {
    long k[3];
    for (int d = 0; d < 3; ++d) {
      const double X = fr.x[3 * i + d] - fr.u[3 * i + d], h = size[d] / n[d];
      k[d] = std::lround(X / h);
      EXPECT_NEAR(X, k[d] * h, 1e-12) << "point " << i;
      umax = std::max(umax, std::abs(fr.u[3 * i + d]));
    }
    distinct.insert({k[0], k[1], k[2]});
  }
  EXPECT_EQ(distinct.size(), points);  // no vertex twice
  EXPECT_GT(umax, 1e-4);               // the preload bends it: the geometry is the deformed one
  std::vector<int> used(points, 0);
  for (std::size_t c = 0; c < fr.cells; ++c) {
    const std::uint32_t* v = &fr.hex[8 * c];
    for (int j = 0; j < 8; ++j) used.at(v[j]) = 1;
    auto e = [&](int j, int d) { return fr.x[3 * v[j] + d] - fr.x[3 * v[0] + d]; };
    // (p1 - p0) x (p3 - p0) . (p4 - p0) > 0: the bottom face counter-clockwise seen from above.
    const double vol = (e(1, 1) * e(3, 2) - e(1, 2) * e(3, 1)) * e(4, 0) +
                       (e(1, 2) * e(3, 0) - e(1, 0) * e(3, 2)) * e(4, 1) +
                       (e(1, 0) * e(3, 1) - e(1, 1) * e(3, 0)) * e(4, 2);
    EXPECT_GT(vol, 0) << "cell " << c;
  }
  for (std::size_t i = 0; i < points; ++i) EXPECT_TRUE(used[i]) << "point " << i;
}
}  // namespace

// The seed's plate: 3 x 37 x 20 Q1 hexahedra, 3,192 vertices.
TEST(StructureFemFrames, PlateWritesEachVertexOnceAtItsDeformedPosition) {
  const std::string out = std::string(FSI_BINARY_DIR) + "/test_out/structure_fem_frames/q1";
  run_cantilever(out, "");
  const std::string x = slurp(out + "/structure.xdmf");
  EXPECT_NE(x.find("<Topology TopologyType=\"Hexahedron\" NumberOfElements=\"2220\">"),
            std::string::npos);
  EXPECT_NE(x.find("<DataItem Dimensions=\"3192 3\""), std::string::npos);
  EXPECT_NE(x.find("<Attribute Name=\"von_mises\" AttributeType=\"Scalar\" Center=\"Cell\">"),
            std::string::npos);
  for (const char* f : {"/frames/structure_000000.h5", "/frames/structure_000002.h5"})
    check_box_frame(read_frame(out + f), 1, 3, 37, 20);
}

// Q2: the 27 nodes of each cell once, the cell drawn as its 8 linear sub-cells.
TEST(StructureFemFrames, QuadraticCellsAsTheirSubCellsOnSharedNodes) {
  const std::string out = std::string(FSI_BINARY_DIR) + "/test_out/structure_fem_frames/q2";
  run_cantilever(out, "--set structure.element_order=2 --set structure.geometry.cells=[1,2,3]");
  check_box_frame(read_frame(out + "/frames/structure_000002.h5"), 2, 1, 2, 3);
}

// Plane strain (dimension = 2): the dam-break plate's section as quadrilaterals in the x-z plane,
// (p nx + 1)(p nz + 1) points at y = 0, p^2 quadrilaterals per cell, each counter-clockwise seen
// from -y (positive area in (x, z)), and the XDMF topology a Quadrilateral ParaView draws.
TEST(StructureFemFrames, PlaneStrainWritesQuadrilateralsInTheXzPlane) {
  const std::string plate = std::string(FSI_SOURCE_DIR) + "/cases/dam_break_elastic_2d/plate.toml";
  for (const int p : {1, 2}) {
    const std::string out =
        std::string(FSI_BINARY_DIR) + "/test_structure_fem_frames/plane_q" + std::to_string(p);
    fs::remove_all(out);
    fs::create_directories(fs::path(out).parent_path());
    const std::string cmd = kExe + " " + plate + " --out " + out +
                            " --set end_time=0.002 --set output.interval=0.001" +
                            " --set structure.element_order=" + std::to_string(p) +
                            " --set structure.geometry.cells=[3,10] > /dev/null 2> " + out + ".log";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out + ".log");
    const std::string xdmf = slurp(out + "/structure.xdmf");
    EXPECT_NE(xdmf.find("TopologyType=\"Quadrilateral\""), std::string::npos) << xdmf;
    EXPECT_EQ(xdmf.find("Hexahedron"), std::string::npos);
    Frame fr;
    hsize_t n = 0;
    const std::string h5 = out + "/frames/structure_000001.h5";
    fr.x = read_set<double>(h5, "/position", H5T_NATIVE_DOUBLE, &fr.points);
    fr.u = read_set<double>(h5, "/displacement", H5T_NATIVE_DOUBLE, &n);
    fr.hex = read_set<std::uint32_t>(h5, "/quadrilaterals", H5T_NATIVE_UINT32, &fr.cells);
    const std::size_t points = std::size_t(p * 3 + 1) * (p * 10 + 1);
    ASSERT_EQ(fr.points, points);
    ASSERT_EQ(fr.cells, std::size_t(30 * p * p));
    ASSERT_EQ(fr.hex.size(), 4 * fr.cells);
    double umax = 0;
    for (std::size_t i = 0; i < points; ++i) {
      EXPECT_EQ(fr.x[3 * i + 1], 0.0);
      EXPECT_EQ(fr.u[3 * i + 1], 0.0);
      umax = std::max(umax, std::abs(fr.u[3 * i]));
    }
    EXPECT_GT(umax, 1e-4);  // bent: the geometry is the deformed one
    std::vector<int> used(points, 0);
    for (std::size_t c = 0; c < fr.cells; ++c) {
      double area2 = 0;
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t a = fr.hex[4 * c + k], b = fr.hex[4 * c + (k + 1) % 4];
        used.at(a) = 1;
        area2 += fr.x[3 * a] * fr.x[3 * b + 2] - fr.x[3 * b] * fr.x[3 * a + 2];
      }
      EXPECT_GT(area2, 0) << "cell " << c;
    }
    for (std::size_t i = 0; i < points; ++i) EXPECT_TRUE(used[i]) << "point " << i;
  }
}
