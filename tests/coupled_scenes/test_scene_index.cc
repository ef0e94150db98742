// `fsi run` writes DIR/scene.xdmf (issue 19, docs/output.md): the particles, the fluid's walls
// and the structure as three blocks under the same names in every time step, at the times at
// which both solvers wrote a frame, each block naming HDF5 datasets that exist. Two short real
// coupled runs: the elastic plate (structure_fem) and the floating block (structure_rigid).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <map>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

struct Block {
  std::vector<std::string> times;
  std::vector<std::string> frames;  // each frame's XML
};

// The blocks of scene.xdmf: a spatial collection of temporal collections of uniform grids.
std::map<std::string, Block> read_scene(const std::string& text) {
  std::map<std::string, Block> blocks;
  const std::string coll = "GridType=\"Collection\" CollectionType=\"Temporal\">";
  for (std::size_t k = 0; (k = text.find(coll, k)) != std::string::npos;) {
    const std::size_t name_at = text.rfind("<Grid Name=\"", k) + 12;
    const std::string name = text.substr(name_at, text.find('"', name_at) - name_at);
    Block& b = blocks[name];
    const std::size_t end = text.find("\n   </Grid>", k);
    for (std::size_t g = k; (g = text.find("GridType=\"Uniform\">", g)) < end;) {
      const std::size_t close = text.find("</Grid>", g);
      const std::size_t open = text.rfind("<Grid ", g);
      const std::string f = text.substr(open, close - open);
      const std::size_t t = f.find("<Time Value=\"") + 13;
      b.times.push_back(f.substr(t, f.find('"', t) - t));
      b.frames.push_back(f);
      g = close;
    }
    k = end;
  }
  return blocks;
}

// The times of a solver's own index.
std::vector<std::string> times_of(const std::string& xdmf) {
  std::vector<std::string> t;
  const std::string text = slurp(xdmf);
  for (std::size_t k = 0; (k = text.find("<Time Value=\"", k)) != std::string::npos;) {
    k += 13;
    t.push_back(text.substr(k, text.find('"', k) - k));
  }
  return t;
}

std::string attr(const std::string& xml, const std::string& tag, const std::string& key) {
  const std::size_t t = xml.find("<" + tag + " ");
  if (t == std::string::npos) return "";
  const std::size_t k = xml.find(" " + key + "=\"", t);
  if (k == std::string::npos || k > xml.find('>', t)) return "";
  const std::size_t v = k + key.size() + 3;
  return xml.substr(v, xml.find('"', v) - v);
}

// Rows of the dataset "file.h5:/set" (relative to `dir`); -1 when the file or set is missing.
long long rows(const std::string& dir, const std::string& item) {
  const std::size_t colon = item.find(":/");
  if (colon == std::string::npos) return -1;
  const std::string file = dir + "/" + item.substr(0, colon), set = item.substr(colon + 1);
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return -1;
  long long n = -1;
  if (H5Lexists(f, set.c_str(), H5P_DEFAULT) > 0) {
    hid_t d = H5Dopen2(f, set.c_str(), H5P_DEFAULT), s = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    n = static_cast<long long>(dims[0]);
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return n;
}

// Checks the scene of a finished run in `dir`: blocks, times, cells and datasets.
void check_scene(const std::string& dir, const std::string& structure_xdmf, long long particles,
                 long long structure_points, long long structure_cells) {
  const std::string text = slurp(dir + "/scene.xdmf");
  ASSERT_NE(text.find("<Grid Name=\"scene\" GridType=\"Collection\" CollectionType=\"Spatial\">"),
            std::string::npos)
      << text.substr(0, 400);
  const auto blocks = read_scene(text);
  ASSERT_EQ(blocks.size(), 3u);
  for (const char* b : {"particles", "walls", "structure"}) ASSERT_EQ(blocks.count(b), 1u) << b;
  // Every block at every time of the fluid's frames (the structure wrote at the same times).
  const auto fluid_times = times_of(dir + "/fluid/particles.xdmf");
  ASSERT_GE(fluid_times.size(), 3u);
  EXPECT_EQ(times_of(dir + "/structure/" + structure_xdmf), fluid_times);
  for (const auto& [name, b] : blocks) {
    EXPECT_EQ(b.times, fluid_times) << name;
    for (const auto& f : b.frames) {
      EXPECT_NE(f.find("Grid Name=\"" + name + "\""), std::string::npos);
      // Every dataset it names exists with as many rows as its DataItem says.
      for (std::size_t k = 0; (k = f.find("<DataItem ", k)) != std::string::npos; ++k) {
        const std::string item_xml = f.substr(k, f.find("</DataItem>", k) - k);
        const std::string dims = attr(item_xml, "DataItem", "Dimensions");
        const std::string path = item_xml.substr(item_xml.find('>') + 1);
        EXPECT_EQ(rows(dir, path), std::stoll(dims)) << name << ": " << path;
      }
    }
  }
  // Particles: one vertex cell per particle. Structure: its hexahedra on shared nodes.
  for (const auto& f : blocks.at("particles").frames) {
    EXPECT_EQ(attr(f, "Topology", "TopologyType"), "Polyvertex");
    EXPECT_EQ(attr(f, "Topology", "NumberOfElements"), std::to_string(particles));
    EXPECT_NE(f.find("/connectivity</DataItem>"), std::string::npos);
  }
  for (const auto& f : blocks.at("structure").frames) {
    EXPECT_EQ(attr(f, "Topology", "TopologyType"), "Hexahedron");
    EXPECT_EQ(attr(f, "Topology", "NumberOfElements"), std::to_string(structure_cells));
    EXPECT_NE(f.find("<DataItem Dimensions=\"" + std::to_string(structure_points) + " 3\""),
              std::string::npos);
  }
}

}  // namespace

// The default scene's plate (3 x 37 x 20 Q1 elements, 3,192 vertices) with its 6,561
// particles (coarsen 2), for 0.004 s: frames at 0, ~0.002 s and the end.
TEST(SceneIndex, ElasticPlateAndParticlesInOneSceneAtTheSameTimes) {
  const std::string dir = scene_dir("scene_index_elastic");
  Process p = fsi_run(source("cases/dam_break_elastic/multi.toml"), dir,
                      {"coarsen=2", "end_time=0.004", "output.frame_interval=0.002"});
  ASSERT_EQ(wait(p, 280), 0) << slurp(p.log);
  EXPECT_TRUE(contains(slurp(p.log), "fsi: wrote " + dir + "/scene.xdmf: 3 frames"))
      << slurp(p.log);
  check_scene(dir, "structure.xdmf", 6561, 3192, 2220);
}

// structure_rigid: the block's 400 interface hexahedra on their 594 nodes.
TEST(SceneIndex, FloatingBlockAndParticlesInOneSceneAtTheSameTimes) {
  const std::string dir = scene_dir("scene_index_floating");
  Process p = fsi_run(source("cases/floating_block/floating_block.toml"), dir,
                      {"coarsen=2", "end_time=0.05", "output.frame_interval=0.01"});
  ASSERT_EQ(wait(p, 280), 0) << slurp(p.log);
  check_scene(dir, "nodes.xdmf", 2800, 594, 400);
}
