// The checkpoint file (fsi/checkpoint.hpp) and the writers that continue a restarted run
// (CsvWriter, PointFrameWriter): every entry back bit for bit, a truncated file or another case,
// version or thread count refused with one line naming the file, the keep count honoured.
#include "fsi/checkpoint.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "fsi/point_frames.hpp"

namespace {

namespace fs = std::filesystem;

std::string fresh(const std::string& name) {
  const std::string d = std::string(FSI_BINARY_DIR) + "/test_out/checkpoint_file/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const fsi::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Checkpoint, EveryEntryComesBackBitForBit) {
  const std::string dir = fresh("roundtrip");
  fsi::State st;
  st.put("a/reals", std::vector<double>{0.1, -0.0, 4.9e-324, std::nan(""),
                                        std::numeric_limits<double>::infinity()});
  st.put("a/b/i64", std::vector<std::int64_t>{-1, 1ll << 62});
  st.put("i32", std::vector<std::int32_t>{7, -7});
  st.put("u8", std::vector<std::uint8_t>{0, 255});
  st.put("empty", std::vector<double>{});
  st.put_text("text", "two\nlines");
  const fsi::CheckpointMeta meta{"prog", 0xabcdef0123456789ull, 3, 42, 1.5};
  const auto bytes = fsi::write_checkpoint(dir, meta, st, 0);
  EXPECT_GT(bytes, 0u);
  const auto back = fsi::read_checkpoint(fsi::find_checkpoint(dir, "prog"), meta, true);
  for (const auto& [k, v] : st.items()) {
    ASSERT_TRUE(back.has(k)) << k;
    if (k == "a/reals") {  // NaN != NaN: compare the bits
      const auto& x = std::get<std::vector<double>>(v);
      const auto& y = back.get<double>(k);
      ASSERT_EQ(x.size(), y.size());
      EXPECT_EQ(0, std::memcmp(x.data(), y.data(), 8 * x.size()));
    } else {
      EXPECT_TRUE(back.items().at(k) == v) << k;
    }
  }
  EXPECT_EQ(back.integer("meta/index"), 42);
  EXPECT_EQ(back.real("meta/time"), 1.5);
  EXPECT_EQ(back.text("meta/program"), "prog");
}

TEST(Checkpoint, RefusesTruncatedForeignAndOtherThreadFilesNamingThem) {
  const std::string dir = fresh("refusals");
  fsi::State st;
  st.put("x", std::vector<double>(1000, 1.0));
  const fsi::CheckpointMeta meta{"prog", 1, 2, 7, 0.0};
  fsi::write_checkpoint(dir, meta, st, 0);
  const std::string path = fsi::find_checkpoint(dir, "prog");
  auto other = meta;
  other.case_hash = 2;
  EXPECT_NE(message([&] {
              fsi::read_checkpoint(path, other, true);
            }).find(path + ": a checkpoint of another case"),
            std::string::npos);
  other = meta;
  other.threads = 1;
  EXPECT_NE(
      message([&] { fsi::read_checkpoint(path, other, true); }).find("written with 2 threads"),
      std::string::npos);
  EXPECT_NO_THROW(fsi::read_checkpoint(path, other, false));  // where threads do not matter
  other = meta;
  other.program = "another";
  EXPECT_NE(message([&] { fsi::read_checkpoint(path, other, true); }).find("a checkpoint of prog"),
            std::string::npos);
  // Truncated at any of several lengths: refused, never read as a shorter state.
  const auto size = fs::file_size(path);
  for (double f : {0.0, 0.1, 0.5, 0.9, 0.999}) {
    const std::string cut = dir + "/cut.h5";
    fs::copy_file(path, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, static_cast<std::uintmax_t>(f * size));
    EXPECT_NE(message([&] { fsi::read_checkpoint(cut, meta, true); }).find("truncated"),
              std::string::npos)
        << f;
  }
  EXPECT_NE(message([&] { fsi::find_checkpoint(fresh("none"), "prog"); }).find("no checkpoint"),
            std::string::npos);
  // Written by another version: its meta/version replaced in place.
  {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Ldelete(f, "meta/version", H5P_DEFAULT);
    const std::string old = "0.0.1+checkpoint0";
    hsize_t n = old.size();
    hid_t sp = H5Screate_simple(1, &n, nullptr);
    hid_t d =
        H5Dcreate2(f, "meta/version", H5T_NATIVE_CHAR, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_CHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, old.data());
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
  }
  EXPECT_NE(message([&] {
              fsi::read_checkpoint(path, meta, true);
            }).find("written by version 0.0.1+checkpoint0"),
            std::string::npos);
}

TEST(Checkpoint, KeepsTheNewestAndIgnoresHalfWrittenFiles) {
  const std::string dir = fresh("keep");
  fsi::State st;
  st.put_real("x", 1);
  for (int i = 1; i <= 5; ++i) fsi::write_checkpoint(dir, {"prog", 1, 1, 10 * i, 0.0}, st, 2);
  // A kill during a write leaves a .tmp: not a checkpoint.
  std::ofstream(fsi::checkpoint_path(dir, "prog", 60) + ".tmp") << "half";
  const auto all = fsi::list_checkpoints(dir, "prog");
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].index, 40);
  EXPECT_EQ(all[1].index, 50);
  EXPECT_EQ(fsi::find_checkpoint(dir, "prog"), fsi::checkpoint_path(dir, "prog", 50));
}

TEST(Checkpoint, RestartHashIgnoresEndTimeAndCheckpointKeysOnly) {
  const std::string text = "end_time = 1.0\n[fluid]\ndensity = 1000.0\n";
  const auto h = [&](std::vector<std::string> sets) {
    return fsi::restart_hash(fsi::CaseFile::parse(text, "case.toml", sets));
  };
  EXPECT_EQ(h({}), h({"end_time=2.0", "output.checkpoint_interval=0.1"}));
  EXPECT_NE(h({}), h({"fluid.density=999.0"}));
}

TEST(Checkpoint, CsvAndFramesContinueWhereTheCheckpointWas) {
  const std::string dir = fresh("writers");
  std::uint64_t at = 0;
  std::string frames;
  {
    fsi::CsvWriter w(dir + "/ts.csv", {"t", "x"});
    fsi::PointFrameWriter p(dir, "points");
    w.row({0, 1});
    p.write(0.0, {0, 0, 0}, {});
    at = w.bytes();
    frames = p.state();
    w.row({1, 2});  // after the checkpoint: dropped on restart
    p.write(1.0, {1, 1, 1}, {});
  }
  {
    fsi::CsvWriter w(dir + "/ts.csv", {"t", "x"}, at);
    fsi::PointFrameWriter p(dir, "points", "", frames);
    EXPECT_EQ(p.frames(), 1);
    w.row({1, 3});
    p.write(1.0, {2, 2, 2}, {});
    EXPECT_EQ(p.frames(), 2);
  }
  std::ifstream in(dir + "/ts.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "t,x\n0,1\n1,3\n");
  EXPECT_NE(message([&] {
              fsi::CsvWriter(dir + "/ts.csv", {"t", "y"}, at);
            }).find("columns"),
            std::string::npos);
  EXPECT_NE(message([&] {
              fsi::CsvWriter(dir + "/ts.csv", {"t", "x"}, 1u << 20);
            }).find("shorter"),
            std::string::npos);
}

}  // namespace
