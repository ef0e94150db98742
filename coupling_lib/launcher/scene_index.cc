#include "scene_index.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace fsi::launcher {

namespace fs = std::filesystem;

namespace {

struct Frame {
  double time;
  std::string time_text;
  std::string body;  // Topology, Geometry and Attributes, HDF paths relative to scene.xdmf
};

// Prefixes every HDF5 path (`<DataItem ... Format="HDF">file.h5:/set</DataItem>`) with `prefix`.
std::string rebase(const std::string& body, const std::string& prefix) {
  if (prefix.empty()) return body;
  const std::string tag = "Format=\"HDF\">";
  std::string out;
  std::size_t from = 0;
  for (std::size_t k; (k = body.find(tag, from)) != std::string::npos;) {
    out.append(body, from, k + tag.size() - from);
    out += prefix;
    from = k + tag.size();
  }
  return out + body.substr(from);
}

// The frames of an index written by fsi::PointFrameWriter: uniform grids, each with one Time.
// Two frames at one time (a solver's regular frame and its final one) keep the later.
std::vector<Frame> read_frames(const std::string& xdmf, const std::string& prefix) {
  std::ifstream in(xdmf);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<Frame> frames;
  const std::string open = "GridType=\"Uniform\">", time = "<Time Value=\"", close = "</Grid>";
  for (std::size_t k = 0; (k = text.find(open, k)) != std::string::npos;) {
    const std::size_t t0 = text.find(time, k), end = text.find(close, k);
    if (t0 == std::string::npos || end == std::string::npos || t0 > end)
      throw RunError(xdmf + ": a frame without <Time Value=...>: not written by fsi's writer");
    const std::size_t t1 = text.find('"', t0 + time.size());
    const std::size_t body = text.find('\n', t1) + 1;
    Frame f;
    f.time_text = text.substr(t0 + time.size(), t1 - t0 - time.size());
    char* stop = nullptr;
    f.time = std::strtod(f.time_text.c_str(), &stop);
    if (stop == f.time_text.c_str() || !std::isfinite(f.time))
      throw RunError(xdmf + ": frame time '" + f.time_text + "' is not a number");
    // Up to the line of </Grid>, without its indentation.
    f.body = rebase(text.substr(body, text.rfind('\n', end) + 1 - body), prefix);
    if (!frames.empty() && frames.back().time == f.time)
      frames.back() = std::move(f);
    else
      frames.push_back(std::move(f));
    k = end;
  }
  return frames;
}

bool same_time(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

std::string indent(const std::string& body) {
  std::string out;
  std::istringstream in(body);
  for (std::string line; std::getline(in, line);) out += " " + line + "\n";
  return out;
}

}  // namespace

SceneIndex write_scene_index(const std::string& path, const std::vector<SceneSource>& sources) {
  const fs::path here = fs::absolute(fs::path(path)).parent_path();
  std::vector<std::vector<Frame>> frames;
  std::vector<const SceneSource*> used;
  for (const auto& s : sources) {
    std::string prefix = fs::absolute(fs::path(s.xdmf)).parent_path().lexically_relative(here);
    prefix = prefix == "." || prefix.empty() ? "" : prefix + "/";
    auto f = read_frames(s.xdmf, prefix);
    if (f.empty()) continue;
    frames.push_back(std::move(f));
    used.push_back(&s);
  }
  SceneIndex idx;
  // Pair the frames: one scene time per frame of the first source that every other source has.
  std::vector<std::vector<const Frame*>> steps;  // [time][source]
  if (!used.empty() && used[0] == &sources[0]) {
    for (const auto& s : used) idx.blocks.push_back(s->block);
    for (const Frame& lead : frames[0]) {
      std::vector<const Frame*> step = {&lead};
      for (std::size_t b = 1; b < frames.size(); ++b) {
        const Frame* pick = nullptr;
        for (const Frame& f : frames[b]) {
          if (used[b]->pairing == SceneSource::Pairing::same_time && same_time(f.time, lead.time))
            pick = &f;
          if (used[b]->pairing == SceneSource::Pairing::latest &&
              (f.time <= lead.time || same_time(f.time, lead.time)))
            pick = &f;
        }
        if (!pick) break;
        step.push_back(pick);
      }
      if (step.size() == frames.size())
        steps.push_back(step);
      else
        ++idx.left_out;
    }
    idx.frames = static_cast<int>(steps.size());
  }
  // A spatial collection of one temporal collection per block, all at the same times. In this
  // nesting ParaView 5.11's "XDMF Reader" names each block after its collection in every time
  // step; in a temporal collection of spatial ones every reader makes the names unique across
  // the file (particles, particles[1], ...), and Xdmf3ReaderS/T leave these blocks unnamed
  // (docs/paraview.md).
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"scene\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
  for (std::size_t b = 0; b < idx.blocks.size() && !steps.empty(); ++b) {
    const std::string& name = idx.blocks[b];
    x << "   <Grid Name=\"" << name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& step : steps)
      x << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
        << "     <Time Value=\"" << step[0]->time_text << "\"/>\n"
        << indent(step[b]->body) << "    </Grid>\n";
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_file_atomic(path, x.str());
  return idx;
}

}  // namespace fsi::launcher
