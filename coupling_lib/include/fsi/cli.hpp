// The command line every solver shares: PROGRAM CASE.toml --out DIR [--set key=value ...].
#pragma once

#include <map>
#include <string>
#include <vector>

namespace fsi {

struct CommandLine {
  std::string case_path;
  std::string out_dir;
  std::vector<std::string> overrides;       // from --set, in order
  std::map<std::string, std::string> opts;  // other --name value options the program declared
  bool help = false;
  /// --restart DIR (programs that declare "--restart" in `extra`): continue the run whose output
  /// folder is DIR from its newest checkpoint. Writes into DIR: --out, if given, must be DIR.
  std::string restart_dir;
};

/// Parses argv. `extra` lists the additional "--name" options that take a value (for example
/// "--endpoint"). Throws InputError for unknown options, missing values, an empty --out and any
/// option but --set given twice (the second would silently win). `out_required`:
/// whether --out must be given (otherwise it defaults to "out/<case stem>").
CommandLine parse_command_line(int argc, char** argv, const std::vector<std::string>& extra = {},
                               bool out_required = false);

}  // namespace fsi
