// A deterministic mutation fuzzer for fuzz_target.cc, in plain C++ (no clang needed): takes the
// corpus (tests/fuzz/corpus), mutates its inputs with a fixed seed (bit flips, byte runs
// inserted, removed or repeated, tokens of TOML and of numbers spliced in, two inputs crossed)
// for the given seconds and calls LLVMFuzzerTestOneInput on each. It fails (exit 1) on a crash
// or an abort (an undocumented exception), and on an input that runs past the time bound (a
// hang); the input is written to FINDINGS_DIR/finding-<n> first, to replay with
// `fsi_fuzz_runner --replay FILE`.
//
// usage: fsi_fuzz_runner SECONDS CORPUS_DIR FINDINGS_DIR [SEED]
//        fsi_fuzz_runner --replay FILE
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// The input being run, kept where a signal handler can write it out (async-signal-safe).
char g_finding_path[4096];
const std::uint8_t* g_data = nullptr;
std::size_t g_size = 0;
const char* g_why = "";

extern "C" void on_finding(int sig) {
  const int fd = ::open(g_finding_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    if (g_data && g_size) (void)!::write(fd, g_data, g_size);
    ::close(fd);
  }
  const char* what = sig == SIGALRM ? "an input ran past the time bound (a hang): "
                                    : "an input crashed or aborted: ";
  (void)!::write(2, "fsi_fuzz_runner: ", 17);
  (void)!::write(2, what, std::strlen(what));
  (void)!::write(2, g_finding_path, std::strlen(g_finding_path));
  (void)!::write(2, "\n", 1);
  (void)g_why;
  ::_exit(1);
}

struct Rng {  // xorshift64*: the same mutations on every machine
  std::uint64_t s;
  std::uint64_t next() {
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(next() % n) : 0; }
};

const char* const kTokens[] = {"[",
                               "]",
                               "[[",
                               "]]",
                               "=",
                               "\"",
                               "'",
                               ".",
                               ",",
                               "\n",
                               "#",
                               "{",
                               "}",
                               "0",
                               "-1",
                               "1e400",
                               "nan",
                               "inf",
                               "-inf",
                               "1e-320",
                               "0x7fffffffffffffff",
                               "9223372036854775808",
                               "true",
                               "\"\"\"",
                               "'''",
                               "\\u0000",
                               "\\",
                               "end_time = ",
                               "[fluid]",
                               "[[fluid.region]]",
                               "spacing = ",
                               "min = [0.0, 0.0, 0.0]",
                               "\n--set ",
                               "a[1]=",
                               "a[x].b=",
                               "fluid.region[9].c=",
                               "FSIC",
                               "\xff\xff\xff\xff",
                               "\x00\x00\x00\x00",
                               "\x01\x00\x00\x00"};

std::vector<std::uint8_t> mutate(std::vector<std::uint8_t> d,
                                 const std::vector<std::uint8_t>& other, Rng& r) {
  const int rounds = 1 + static_cast<int>(r.below(6));
  for (int k = 0; k < rounds; ++k) {
    switch (r.below(7)) {
      case 0:  // flip a bit
        if (!d.empty()) d[r.below(d.size())] ^= static_cast<std::uint8_t>(1u << r.below(8));
        break;
      case 1:  // a random byte
        if (!d.empty()) d[r.below(d.size())] = static_cast<std::uint8_t>(r.next());
        break;
      case 2: {  // remove a run
        if (d.size() < 2) break;
        const std::size_t a = r.below(d.size()),
                          n = 1 + r.below(std::min<std::size_t>(16, d.size() - a));
        d.erase(d.begin() + static_cast<long>(a), d.begin() + static_cast<long>(a + n));
        break;
      }
      case 3: {  // repeat a run
        if (d.empty() || d.size() > 8192) break;
        const std::size_t a = r.below(d.size()),
                          n = 1 + r.below(std::min<std::size_t>(32, d.size() - a));
        const std::vector<std::uint8_t> run(d.begin() + static_cast<long>(a),
                                            d.begin() + static_cast<long>(a + n));
        d.insert(d.begin() + static_cast<long>(a), run.begin(), run.end());
        break;
      }
      case 4:
      case 5: {  // a token
        const char* t = kTokens[r.below(sizeof kTokens / sizeof *kTokens)];
        const std::size_t len = std::max<std::size_t>(1, std::strlen(t));
        d.insert(d.begin() + static_cast<long>(r.below(d.size() + 1)), t, t + len);
        break;
      }
      default: {  // cross with another input
        if (other.empty()) break;
        const std::size_t a = r.below(other.size()), n = 1 + r.below(other.size() - a);
        d.insert(d.begin() + static_cast<long>(r.below(d.size() + 1)),
                 other.begin() + static_cast<long>(a), other.begin() + static_cast<long>(a + n));
        break;
      }
    }
  }
  if (d.size() > 65536) d.resize(65536);
  return d;
}

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--replay") {
    const auto d = slurp(argv[2]);
    LLVMFuzzerTestOneInput(d.data(), d.size());
    std::printf("fsi_fuzz_runner: %s ran without a finding\n", argv[2]);
    return 0;
  }
  if (argc < 4) {
    std::fprintf(stderr, "usage: fsi_fuzz_runner SECONDS CORPUS_DIR FINDINGS_DIR [SEED]\n");
    return 2;
  }
  const double seconds = std::atof(argv[1]);
  std::vector<std::vector<std::uint8_t>> corpus;
  std::vector<std::filesystem::path> names;
  for (const auto& e : std::filesystem::directory_iterator(argv[2]))
    if (e.is_regular_file()) names.push_back(e.path());
  std::sort(names.begin(), names.end());  // the same order everywhere
  for (const auto& n : names) corpus.push_back(slurp(n));
  if (corpus.empty()) {
    std::fprintf(stderr, "fsi_fuzz_runner: no inputs in %s\n", argv[2]);
    return 2;
  }
  std::filesystem::create_directories(argv[3]);
  std::snprintf(g_finding_path, sizeof g_finding_path, "%s/finding", argv[3]);
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL, SIGALRM}) signal(sig, on_finding);
  Rng rng{argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 0x34ull};
  if (rng.s == 0) rng.s = 1;

  // Each input gets a bound of 2 s (the slowest corpus input takes well under a millisecond).
  const auto run = [&](const std::vector<std::uint8_t>& d) {
    g_data = d.data(), g_size = d.size();
    alarm(2);
    LLVMFuzzerTestOneInput(d.data(), d.size());
    alarm(0);
  };
  for (const auto& d : corpus) run(d);  // the corpus itself first
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t runs = 0;
  for (;;) {
    for (int k = 0; k < 64; ++k) {
      const auto& base = corpus[rng.below(corpus.size())];
      const auto& other = corpus[rng.below(corpus.size())];
      run(mutate(base, other, rng));
      ++runs;
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (el >= seconds) {
      std::printf(
          "fsi_fuzz_runner: %llu mutated inputs in %.0f s from %zu corpus inputs, no "
          "finding\n",
          static_cast<unsigned long long>(runs), el, corpus.size());
      return 0;
    }
  }
}
