// Compiled twice, like point_frames.cc (coupling_lib/CMakeLists.txt, structure_fem/CMakeLists.txt):
// against serial HDF5 for fluid_mps and structure_rigid, against the MPI build deal.II links for
// structure_fem. Only the serial API is used.
#include "fsi/checkpoint.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "fsi/error.hpp"
#include "fsi/output.hpp"

#ifndef FSI_PROGRAM_VERSION
#define FSI_PROGRAM_VERSION "unknown"
#endif

namespace fsi {

namespace fs = std::filesystem;

// Bumped when the layout of a checkpoint changes, so that an old file is refused by name.
static const char* const kVersion = FSI_PROGRAM_VERSION "+checkpoint1";

const char* program_version() { return kVersion; }

std::uint64_t restart_hash(const CaseFile& c) {
  const auto fixed =
      CaseFile::parse(c.resolved_toml(), "restart hash",
                      {"end_time=0", "output.checkpoint_interval=0", "output.checkpoint_keep=0"});
  return fixed.hash();
}

std::string checkpoint_dir(const std::string& out_dir) { return out_dir + "/checkpoints"; }

std::string checkpoint_path(const std::string& out_dir, const std::string& program,
                            std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%012lld.h5", static_cast<long long>(index));
  return checkpoint_dir(out_dir) + "/" + program + buf;
}

std::vector<CheckpointEntry> list_checkpoints(const std::string& out_dir,
                                              const std::string& program) {
  std::vector<CheckpointEntry> out;
  std::error_code ec;
  const std::string prefix = program + "_";
  for (const auto& e : fs::directory_iterator(checkpoint_dir(out_dir), ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != prefix.size() + 15 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 3, 3, ".h5") != 0)
      continue;
    const std::string digits = name.substr(prefix.size(), 12);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    out.push_back({std::stoll(digits), e.path().string()});
  }
  std::sort(out.begin(), out.end(),
            [](const CheckpointEntry& a, const CheckpointEntry& b) { return a.index < b.index; });
  return out;
}

namespace {

std::string hex64(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

template <class T>
void write_array(hid_t file, const std::string& name, hid_t type, const std::vector<T>& v,
                 hid_t lcpl) {
  // Zero-length arrays are legal state (no bodies, no wall list): a 1-D dataset of size 0.
  hsize_t dims[1] = {v.size()};
  hid_t space = H5Screate_simple(1, dims, nullptr);
  hid_t set = H5Dcreate2(file, name.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st =
      set < 0 ? -1 : (v.empty() ? 0 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()));
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (st < 0) throw RunError("HDF5: cannot write checkpoint entry " + name);
}

void write_text(hid_t file, const std::string& name, const std::string& s, hid_t lcpl) {
  // Text as bytes: no string types to agree on between the two HDF5 builds.
  write_array(file, name, H5T_NATIVE_CHAR, std::vector<char>(s.begin(), s.end()), lcpl);
}

void sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

struct Visit {
  State* state;
  std::string error;
};

template <class T>
bool read_array(hid_t set, hid_t type, std::vector<T>& v) {
  hid_t space = H5Dget_space(set);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  H5Sclose(space);
  if (n < 0) return false;
  v.resize(static_cast<std::size_t>(n));
  return n == 0 || H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
}

herr_t visit_link(hid_t group, const char* name, const H5L_info_t*, void* data) {
  auto& vis = *static_cast<Visit*>(data);
  H5O_info_t info;
  if (H5Oget_info_by_name(group, name, &info, H5P_DEFAULT) < 0) {
    vis.error = std::string("cannot read ") + name;
    return -1;
  }
  if (info.type != H5O_TYPE_DATASET) return 0;
  hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  if (set < 0) {
    vis.error = std::string("cannot open ") + name;
    return -1;
  }
  hid_t type = H5Dget_type(set);
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  const bool is_signed = cls == H5T_INTEGER && H5Tget_sign(type) == H5T_SGN_2;
  H5Tclose(type);
  bool ok = false;
  auto& items = vis.state->items();
  if (cls == H5T_FLOAT && size == 8) {
    std::vector<double> v;
    ok = read_array(set, H5T_NATIVE_DOUBLE, v);
    items[name] = std::move(v);
  } else if (cls == H5T_INTEGER && size == 8) {
    std::vector<std::int64_t> v;
    ok = read_array(set, H5T_NATIVE_INT64, v);
    items[name] = std::move(v);
  } else if (cls == H5T_INTEGER && size == 4) {
    std::vector<std::int32_t> v;
    ok = read_array(set, H5T_NATIVE_INT32, v);
    items[name] = std::move(v);
  } else if (cls == H5T_INTEGER && size == 1 && !is_signed) {
    std::vector<std::uint8_t> v;
    ok = read_array(set, H5T_NATIVE_UINT8, v);
    items[name] = std::move(v);
  } else if (cls == H5T_INTEGER && size == 1) {
    std::vector<char> v;
    ok = read_array(set, H5T_NATIVE_CHAR, v);
    items[name] = std::string(v.begin(), v.end());
  }
  H5Dclose(set);
  if (!ok) {
    vis.error = std::string("cannot read dataset ") + name;
    return -1;
  }
  return 0;
}

}  // namespace

std::uint64_t write_checkpoint(const std::string& out_dir, const CheckpointMeta& meta, State state,
                               int keep) {
  make_output_dir(checkpoint_dir(out_dir));
  const std::string path = checkpoint_path(out_dir, meta.program, meta.index);
  const std::string tmp = path + ".tmp";
  state.put_text("meta/program", meta.program);
  state.put_text("meta/version", program_version());
  state.put_text("meta/case_hash", hex64(meta.case_hash));
  state.put_int("meta/threads", meta.threads);
  state.put_int("meta/index", meta.index);
  state.put_real("meta/time", meta.time);
  // Last entry written: a file without it was never finished (belt and braces: the rename
  // already guarantees that).
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw RunError(tmp + ": cannot create checkpoint file");
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  try {
    for (const auto& [key, value] : state.items()) {
      if (const auto* v = std::get_if<std::vector<double>>(&value))
        write_array(file, key, H5T_NATIVE_DOUBLE, *v, lcpl);
      else if (const auto* v = std::get_if<std::vector<std::int64_t>>(&value))
        write_array(file, key, H5T_NATIVE_INT64, *v, lcpl);
      else if (const auto* v = std::get_if<std::vector<std::int32_t>>(&value))
        write_array(file, key, H5T_NATIVE_INT32, *v, lcpl);
      else if (const auto* v = std::get_if<std::vector<std::uint8_t>>(&value))
        write_array(file, key, H5T_NATIVE_UINT8, *v, lcpl);
      else
        write_text(file, key, std::get<std::string>(value), lcpl);
    }
    write_text(file, "meta/complete", "yes", lcpl);
  } catch (...) {
    H5Pclose(lcpl);
    H5Fclose(file);
    throw;
  }
  H5Pclose(lcpl);
  if (H5Fclose(file) < 0) throw RunError(tmp + ": cannot close checkpoint file");
  sync_path(tmp);  // the data on disk before the name that promises it is complete
  std::error_code ec;
  const auto bytes = fs::file_size(tmp, ec);
  fs::rename(tmp, path, ec);
  if (ec) throw RunError(path + ": cannot rename checkpoint (" + ec.message() + ")");
  sync_path(checkpoint_dir(out_dir));
  if (keep > 0) {
    auto all = list_checkpoints(out_dir, meta.program);
    for (std::size_t i = 0; i + keep < all.size(); ++i) fs::remove(all[i].path, ec);
  }
  return bytes;
}

State read_checkpoint_file(const std::string& path) {
  State st;
  st.source = path;
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such checkpoint file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw InputError(path + ": not a readable checkpoint (truncated, or not an HDF5 file)");
  Visit vis{&st, ""};
  const herr_t rc = H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, visit_link, &vis);
  H5Fclose(file);
  if (rc < 0)
    throw InputError(path + ": not a readable checkpoint (truncated or damaged: " +
                     (vis.error.empty() ? std::string("cannot list its datasets") : vis.error) +
                     ")");
  if (!st.has("meta/complete") || !st.has("meta/program"))
    throw InputError(path + ": not a complete checkpoint (no meta/complete)");
  return st;
}

State read_checkpoint(const std::string& path, const CheckpointMeta& expect, bool threads_matter) {
  State st = read_checkpoint_file(path);
  const std::string& program = st.text("meta/program");
  if (program != expect.program)
    throw InputError(path + ": a checkpoint of " + program + ", not of " + expect.program);
  if (st.text("meta/version") != program_version())
    throw InputError(path + ": written by version " + st.text("meta/version") +
                     ", this is version " + program_version() +
                     " (a checkpoint continues only in the version that wrote it)");
  if (st.text("meta/case_hash") != hex64(expect.case_hash))
    throw InputError(path + ": a checkpoint of another case (restart hash " +
                     st.text("meta/case_hash") + ", this case's is " + hex64(expect.case_hash) +
                     "; only end_time and output.checkpoint_* may change on restart)");
  if (threads_matter && st.integer("meta/threads") != expect.threads)
    throw InputError(path + ": written with " + std::to_string(st.integer("meta/threads")) +
                     " threads, this run has " + std::to_string(expect.threads) +
                     " (results depend on the thread count: set OMP_NUM_THREADS=" +
                     std::to_string(st.integer("meta/threads")) + ")");
  return st;
}

std::int64_t restart_index(const CommandLine& cl) {
  const auto it = cl.opts.find("--restart-at");
  if (it == cl.opts.end()) return -1;
  if (cl.restart_dir.empty()) throw InputError("--restart-at needs --restart DIR");
  const std::string& v = it->second;
  if (v.empty() || v.size() > 18 || v.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("--restart-at " + v + ": not a step or exchange index (0, 1, 2, ...)");
  return std::stoll(v);
}

std::string find_checkpoint(const std::string& out_dir, const std::string& program,
                            std::int64_t index) {
  const auto all = list_checkpoints(out_dir, program);
  if (all.empty())
    throw InputError(checkpoint_dir(out_dir) + ": no checkpoint of " + program +
                     " to restart from");
  if (index < 0) return all.back().path;
  for (const auto& e : all)
    if (e.index == index) return e.path;
  throw InputError(checkpoint_dir(out_dir) + ": no checkpoint of " + program + " at index " +
                   std::to_string(index));
}

}  // namespace fsi
