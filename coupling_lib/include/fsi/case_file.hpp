// A scene's TOML case file with command-line overrides and strict key checking.
//
// Every key a program reads is marked as used; check_all_used() then rejects any key that nobody
// read (a typo such as `densty`) and names it with its file and line. Keys are dotted paths,
// arrays of tables are indexed: "fluid.region[1].spacing".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fsi {

/// The most a case file may hold (16 MiB): the largest case in the tree is a few kB, and a case
/// that is not one (/dev/zero, a log) must be refused before it fills the memory.
constexpr std::size_t kMaxCaseFileBytes = std::size_t(16) << 20;

/// The whole of an input file (a case file, a reference curve) named by the user: refused with
/// InputError "<path>: ..." when it cannot be opened, is not a regular file (a directory, a FIFO
/// that would block the read forever, a device such as /dev/zero that never ends) or holds more
/// than `max_bytes`. `what` names it in the message ("case file", "reference curve").
std::string read_input_file(const std::string& path, const std::string& what,
                            std::size_t max_bytes = kMaxCaseFileBytes);

/// The rows of a file of number pairs (a reference curve: x, y per row), read with
/// read_input_file. '#' starts a comment; fields are separated by commas, blanks, tabs or
/// semicolons; blank lines are skipped. Every other row must be exactly two finite numbers:
/// InputError "<path>:<line>: ..." names text, NaN / inf, a number out of range (1e400) and a
/// row of one or of three fields, rather than dropping the row. Each pair comes with its line.
struct NumberPair {
  double x, y;
  long line;
};
std::vector<NumberPair> read_number_pairs(const std::string& path, const std::string& what);

class CaseFile {
 public:
  /// Parses `path` and applies overrides of the form "section.key=value" (value in TOML syntax;
  /// a bare word that is not valid TOML is taken as a string). Throws InputError; the file is
  /// read with read_input_file (a regular file of at most kMaxCaseFileBytes).
  static CaseFile load(const std::string& path, const std::vector<std::string>& overrides = {});
  /// Same, from text in memory (tests); `name` is used in messages in place of a file name.
  static CaseFile parse(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides = {});

  CaseFile(CaseFile&&) noexcept;
  CaseFile& operator=(CaseFile&&) noexcept;
  ~CaseFile();

  bool has(const std::string& key) const;

  // Required values: throw InputError naming the key when missing or of the wrong type.
  double get_double(const std::string& key) const;
  long get_int(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  std::string get_string(const std::string& key) const;
  std::vector<double> get_doubles(const std::string& key) const;

  // Optional values with a default.
  double get_double(const std::string& key, double fallback) const;
  long get_int(const std::string& key, long fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  std::vector<double> get_doubles(const std::string& key,
                                  const std::vector<double>& fallback) const;

  /// A positive (> 0) real; the message names the key and value otherwise.
  double get_positive(const std::string& key) const;
  double get_positive(const std::string& key, double fallback) const;
  /// A vector of exactly n reals.
  std::vector<double> get_vector(const std::string& key, std::size_t n) const;
  std::vector<double> get_vector(const std::string& key, std::size_t n,
                                 const std::vector<double>& fallback) const;

  /// Number of entries of an array of tables ([[fluid.region]]); 0 when absent.
  std::size_t count(const std::string& key) const;
  /// Marks a whole table (or key) as read, for sections another program owns.
  void mark_used(const std::string& key) const;

  /// Throws InputError for the first key (in file order) nobody read: "case.toml:7: unknown key
  /// ...".
  void check_all_used() const;
  /// Throws InputError "--set key=value: unknown key 'key': nothing read it" for the first
  /// override (--set) that nobody read, unless its top-level section is one of `others` (the
  /// sections other programs of the run read: "fluid", "output", ...). For a program that reads
  /// only its own part of a shared case (the C and Python API), where check_all_used() would
  /// refuse the others' keys: a mistyped --set is still caught.
  void check_overrides_used(const std::vector<std::string>& others) const;

  /// "case.toml:12" for a key (or "--set fluid.c" for an override), for error messages.
  std::string where(const std::string& key) const;
  /// Throws InputError "<where>: <key> = <value>: <what>" when `ok` is false.
  void require(bool ok, const std::string& key, const std::string& what) const;
  /// Throws InputError "missing key '<key>'", naming a near miss in the same table when there
  /// is one ("(found 'end_tim': a typo?)"), which check_all_used() would only report later.
  [[noreturn]] void missing(const std::string& key) const;

  /// The memory a run may plan for, in bytes: [limits] max_memory_gb (10^9 bytes), by default
  /// half the machine's physical memory. Every program reads it, so the key is always known.
  double memory_limit_bytes() const;
  /// Refuses a scene before it allocates: throws InputError "<where(key)>: <what> need about
  /// X GB, above the limit of Y GB (limits.max_memory_gb ...); raise <key> or the limit" when
  /// `bytes` (an estimate) exceeds memory_limit_bytes(). `what` names the counts ("fluid.region[0]:
  /// 8.1e9 particles"), `key` the setting that sizes them.
  void check_memory(const std::string& what, double bytes, const std::string& key) const;

  /// The case as resolved (overrides applied), in TOML; written beside every run's output.
  std::string resolved_toml() const;
  /// FNV-1a hash of resolved_toml(), for the coupling handshake.
  std::uint64_t hash() const;
  const std::string& path() const;

 private:
  struct Impl;
  explicit CaseFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fsi
