#include "fsi/cli.hpp"

#include <algorithm>

#include "fsi/error.hpp"

namespace fsi {

CommandLine parse_command_line(int argc, char** argv, const std::vector<std::string>& extra,
                               bool out_required) {
  CommandLine cl;
  bool out_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](const std::string& name) -> std::string {
      if (i + 1 >= argc) throw InputError(name + ": missing value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      cl.help = true;
    } else if (a == "--out") {
      // Given twice, one of the two folders would be ignored without a word; empty, the run
      // would write into the current folder: both are refused here, for every program.
      const bool again = out_given;
      const std::string first = cl.out_dir;
      cl.out_dir = value(a);
      out_given = true;
      if (again)
        throw InputError("--out given twice ('" + first + "', then '" + cl.out_dir +
                         "'): give one output folder");
      if (cl.out_dir.empty()) throw InputError("--out '': empty folder name (give a folder)");
      if (cl.out_dir.find_first_not_of(" \t") == std::string::npos)
        throw InputError("--out '" + cl.out_dir +
                         "': a folder name of blanks only (give a folder)");
    } else if (a == "--set") {
      cl.overrides.push_back(value(a));
    } else if (a.rfind("--set=", 0) == 0) {
      cl.overrides.push_back(a.substr(6));
    } else if (std::find(extra.begin(), extra.end(), a) != extra.end()) {
      // A second value would silently replace the first (--endpoint A --endpoint B).
      const bool again = cl.opts.count(a) > 0;
      const std::string first = again ? cl.opts.at(a) : std::string();
      const std::string v = value(a);
      if (again)
        throw InputError(a + " given twice ('" + first + "', then '" + v + "'): give it once");
      cl.opts[a] = v;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("unknown option '" + a + "' (see --help)");
    } else if (cl.case_path.empty()) {
      cl.case_path = a;
    } else {
      throw InputError("unexpected argument '" + a + "' (one case file only)");
    }
  }
  if (cl.help) return cl;
  if (cl.case_path.empty()) throw InputError("no case file given (see --help)");
  if (cl.opts.count("--restart")) {
    cl.restart_dir = cl.opts.at("--restart");
    if (cl.restart_dir.empty()) throw InputError("--restart: empty folder name");
    if (!cl.out_dir.empty() && cl.out_dir != cl.restart_dir)
      throw InputError("--restart " + cl.restart_dir + " continues the run in that folder: --out " +
                       cl.out_dir + " must be the same folder or left out");
    cl.out_dir = cl.restart_dir;
  }
  if (cl.out_dir.empty()) {
    if (out_required) throw InputError("--out DIR is required");
    std::string stem = cl.case_path.substr(cl.case_path.find_last_of('/') + 1);
    stem = stem.substr(0, stem.rfind('.'));
    cl.out_dir = "out/" + stem;
  }
  return cl;
}

}  // namespace fsi
