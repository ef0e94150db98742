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
}
