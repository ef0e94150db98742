// The fuzz target (issue 34): the case reader (fsi::CaseFile: TOML, --set overrides, typed reads,
// check_all_used, the resolved case) and the wire decoder (fsi::wire: header, handshake, state,
// forces, text). Bad bytes may only ever end in the documented errors, fsi::InputError or
// fsi::wire::FormatError; anything else (another exception, a crash, a sanitizer report, a hang)
// is a finding. The first byte picks the reader, the rest is its input. Built twice: with
// libFuzzer (clang, tests/fuzz/CMakeLists.txt) and under the plain mutation runner
// (mutation_runner.cc), which any compiler builds.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"

namespace {

// Reads a case as the programs do: the keys the solvers read (some present, most not, each type
// tried), the arrays of tables, then the unknown-key check and the resolved text.
void read_case(const std::string& text) {
  // Up to two --set overrides come from the input's last lines ("--set k=v"), so that the
  // override parser is fuzzed with the file.
  std::vector<std::string> overrides;
  std::string body = text;
  for (int k = 0; k < 2; ++k) {
    const auto nl = body.rfind("\n--set ");
    if (nl == std::string::npos) break;
    overrides.push_back(body.substr(nl + 7));
    body.erase(nl);
  }
  const fsi::CaseFile c = fsi::CaseFile::parse(body, "fuzz.toml", overrides);
  static const char* const keys[] = {"end_time",
                                     "coarsen",
                                     "gravity",
                                     "dimension",
                                     "fluid.sound_speed",
                                     "fluid.region[0].spacing",
                                     "fluid.region[0].min",
                                     "structure.solver",
                                     "coupling.exchange_every",
                                     "limits.max_steps"};
  for (const char* k : keys) {
    try {
      if (c.has(k)) (void)c.where(k);
      (void)c.get_double(k, 1.0);
    } catch (const fsi::InputError&) {
    }
    try {
      (void)c.get_string(k, "x");
    } catch (const fsi::InputError&) {
    }
    try {
      (void)c.get_vector(k, 3, {0.0, 0.0, 0.0});
    } catch (const fsi::InputError&) {
    }
    try {
      (void)c.get_int(k, 1);
      (void)c.get_bool(k, true);
      c.require(c.get_positive(k, 1.0) < 1e300, k, "fuzz");
    } catch (const fsi::InputError&) {
    }
  }
  for (const char* t : {"fluid.region", "fluid.wall", "output.reference"}) {
    try {
      const std::size_t n = c.count(t);
      for (std::size_t i = 0; i < n && i < 8; ++i)
        (void)c.get_doubles(std::string(t) + "[" + std::to_string(i) + "].min", {});
    } catch (const fsi::InputError&) {
    }
  }
  (void)c.resolved_toml();
  (void)c.hash();
  try {
    c.check_overrides_used({"fluid"});
  } catch (const fsi::InputError&) {
  }
  c.check_all_used();
}

void decode_wire(const unsigned char* p, std::size_t n) {
  namespace w = fsi::wire;
  if (n == 0) return;
  const unsigned which = p[0] % 5;
  ++p, --n;
  // The node count the receiver expects: from the payload itself (the honest case) or small.
  const std::uint32_t nodes =
      n >= 4 ? w::detail::load<std::uint32_t>(p) % 4096u : static_cast<std::uint32_t>(n % 7);
  std::vector<double> x(3 * std::size_t(nodes) + 1), v(x.size());
  bool finite = false, checkpoint = false, repeat = false;
  std::uint32_t code = 0;
  switch (which) {
    case 0:
      (void)w::decode_header(p, n);
      break;
    case 1:
      (void)w::decode_handshake(p, n, true);
      break;
    case 2:
      w::decode_state(p, n, nodes, x.data(), v.data(), &finite);
      break;
    case 3:
      (void)w::decode_forces(p, n, nodes, x.data(), &finite, &checkpoint, &repeat);
      break;
    default:
      (void)w::decode_text(p, n, &code);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    if (data[0] % 2 == 0)
      read_case(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    else
      decode_wire(data + 1, size - 1);
  } catch (const fsi::InputError&) {  // the documented refusals
  } catch (const fsi::wire::FormatError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: undocumented exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}
