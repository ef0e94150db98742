// CaseFile: toml++ behind a pimpl so that only this translation unit pays for the TOML parser.
#include "fsi/case_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <toml++/toml.h>

#include "fsi/error.hpp"

namespace fsi {

namespace {

struct PathPart {
  std::string key;
  long index = -1;  // >= 0 for "key[i]"
};

std::vector<PathPart> split_path(const std::string& path) {
  std::vector<PathPart> parts;
  std::stringstream ss(path);
  std::string seg;
  while (std::getline(ss, seg, '.')) {
    PathPart p;
    auto lb = seg.find('[');
    if (lb != std::string::npos && seg.back() == ']') {
      p.key = seg.substr(0, lb);
      // Digits only, and few enough for a long: std::stol would throw std::invalid_argument or
      // std::out_of_range for "a[x]" or "a[99999999999999999999]" (a --set the fuzzer wrote).
      const std::string index = seg.substr(lb + 1, seg.size() - lb - 2);
      if (index.empty() || index.size() > 9 ||
          index.find_first_not_of("0123456789") != std::string::npos)
        throw InputError("malformed key '" + path + "': the index [" + index +
                         "] is not a count below 10^9");
      p.index = std::stol(index);
    } else {
      p.key = seg;
    }
    if (p.key.empty()) throw InputError("malformed key '" + path + "'");
    parts.push_back(p);
  }
  if (parts.empty()) throw InputError("empty key");
  return parts;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string strip_indices(const std::string& path) {
  std::string out;
  int depth = 0;
  for (char c : path) {
    if (c == '[') ++depth;
    if (depth == 0) out += c;
    if (c == ']') --depth;
  }
  return out;
}

}  // namespace

struct CaseFile::Impl {
  std::string path;
  toml::table root;
  std::map<std::string, std::string> override_source;  // key -> "--set key=value"
  mutable std::set<std::string> used;

  const toml::node* find(const std::string& key) const {
    const toml::node* node = &root;
    for (const auto& part : split_path(key)) {
      const toml::table* t = node->as_table();
      if (!t) return nullptr;
      node = t->get(part.key);
      if (!node) return nullptr;
      if (part.index >= 0) {
        const toml::array* a = node->as_array();
        if (!a || part.index >= static_cast<long>(a->size())) return nullptr;
        node = a->get(static_cast<std::size_t>(part.index));
      }
    }
    return node;
  }

  std::string where(const std::string& key) const {
    auto it = override_source.find(key);
    if (it != override_source.end()) return it->second;
    if (const toml::node* n = find(key)) {
      const auto& src = n->source();
      if (src.begin.line > 0) return path + ":" + std::to_string(src.begin.line);
    }
    return path;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(where(key) + ": " + key + ": " + what);
  }

  // A required key is absent: a key of the same table spelt almost like it is most likely the
  // user's attempt at it ("end_tim" for "end_time"), so name it and its line.
  [[noreturn]] void missing(const std::string& key) const {
    const auto parts = split_path(key);
    const toml::node* parent = &root;
    if (parts.size() > 1) {
      std::string up;
      for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
        up += (i ? "." : "") + parts[i].key;
        if (parts[i].index >= 0) up += "[" + std::to_string(parts[i].index) + "]";
      }
      parent = find(up);
    }
    const std::string& name = parts.back().key;
    std::string best;
    long best_line = 0;
    std::size_t best_d = std::min<std::size_t>(3, 1 + name.size() / 3);
    if (const toml::table* t = parent ? parent->as_table() : nullptr)
      for (auto&& [k, node] : *t) {
        const std::string cand(k.str());
        if (cand == name) continue;
        const std::size_t d = edit_distance(name, cand);
        if (d < best_d) best_d = d, best = cand, best_line = node.source().begin.line;
      }
    if (best.empty() || parts.back().index >= 0)
      throw InputError(path + ": missing key '" + key + "'");
    const std::string prefix = key.substr(0, key.size() - name.size());
    throw InputError(path + (best_line > 0 ? ":" + std::to_string(best_line) : "") +
                     ": missing key '" + key + "' (found '" + prefix + best + "': a typo?)");
  }

  template <typename T>
  std::optional<T> get(const std::string& key, const char* type_name) const {
    used.insert(key);
    const toml::node* n = find(key);
    if (!n) return std::nullopt;
    auto v = n->value<T>();
    if (!v) fail(key, std::string("expected ") + type_name);
    if constexpr (std::is_same_v<T, double>) {
      if (!std::isfinite(*v)) fail(key, "value is not finite");
    }
    return v;
  }

  std::optional<std::vector<double>> get_array(const std::string& key) const {
    used.insert(key);
    const toml::node* n = find(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "expected an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) fail(key, "expected an array of finite numbers");
      out.push_back(*v);
    }
    return out;
  }

  void set_override(const std::string& spec) {
    auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set " + spec + ": expected section.key=value");
    std::string key = spec.substr(0, eq);
    std::string value = spec.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};  // a bare word: take it as a string
    }
    auto parts = split_path(key);
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      toml::node* child = t->get(parts[i].key);
      if (!child) {
        t->insert(parts[i].key, toml::table{});
        child = t->get(parts[i].key);
      }
      if (parts[i].index >= 0) {
        toml::array* a = child->as_array();
        if (!a || parts[i].index >= static_cast<long>(a->size()))
          throw InputError("--set " + spec + ": no such entry '" + key + "'");
        child = a->get(static_cast<std::size_t>(parts[i].index));
      }
      t = child->as_table();
      if (!t) throw InputError("--set " + spec + ": '" + parts[i].key + "' is not a table");
    }
    if (parts.back().index >= 0) throw InputError("--set " + spec + ": cannot index the last key");
    t->insert_or_assign(parts.back().key, *parsed.get("v"));
    override_source[key] = "--set " + spec;
  }

  // No key of any program takes inf or nan (every read refuses them), and toml++'s printer
  // (resolved_toml, hash) is undefined for them (found by tests/fuzz): refused wherever they are,
  // also in the sections another program reads.
  void refuse_non_finite(const toml::node& n, const std::string& key) const {
    if (const toml::table* t = n.as_table()) {
      for (auto&& [k, child] : *t)
        refuse_non_finite(child,
                          key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()));
    } else if (const toml::array* a = n.as_array()) {
      for (std::size_t i = 0; i < a->size(); ++i)
        refuse_non_finite(*a->get(i), key + "[" + std::to_string(i) + "]");
    } else if (const auto* d = n.as_floating_point()) {
      if (!std::isfinite(d->get())) {
        const auto& src = n.source();
        std::string at = path;
        for (const auto& [k, from] : override_source)
          if (key == k || key.compare(0, k.size() + 1, k + "[") == 0) at = from;
        if (at == path && src.begin.line > 0) at += ":" + std::to_string(src.begin.line);
        throw InputError(at + ": " + key + " = " + (std::isnan(d->get()) ? "nan" : "inf") +
                         ": not a finite number (no key takes inf or nan)");
      }
    }
  }

  struct Leaf {
    std::string key;
    long line;
  };
  void collect_unused(const toml::table& t, const std::string& prefix,
                      std::vector<Leaf>& out) const {
    for (auto&& [k, node] : t) {
      std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (covered(key)) continue;
      if (const toml::table* sub = node.as_table()) {
        collect_unused(*sub, key, out);
      } else if (node.is_array_of_tables()) {
        const toml::array& a = *node.as_array();
        for (std::size_t i = 0; i < a.size(); ++i)
          collect_unused(*a.get(i)->as_table(), key + "[" + std::to_string(i) + "]", out);
      } else {
        out.push_back({key, static_cast<long>(node.source().begin.line)});
      }
    }
  }
  bool covered(const std::string& key) const {
    if (used.count(key)) return true;
    // a table marked used covers its children
    for (auto it = used.begin(); it != used.end(); ++it)
      if (key.size() > it->size() && key.compare(0, it->size(), *it) == 0 &&
          (key[it->size()] == '.' || key[it->size()] == '['))
        return true;
    return false;
  }
};

CaseFile::CaseFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CaseFile::CaseFile(CaseFile&&) noexcept = default;
CaseFile& CaseFile::operator=(CaseFile&&) noexcept = default;
CaseFile::~CaseFile() = default;

// TOML allows no control character but tab outside comments and none at all in strings (and a
// binary file is not a case): refused before the parser sees it. toml++ 3.3 asserts on some (a
// table header "[" followed by one, found by tests/fuzz), which its release build assumes away.
static void refuse_control_characters(const std::string& text, const std::string& where) {
  long line = 1;
  for (unsigned char c : text) {
    if (c == '\n') ++line;
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      throw InputError(where + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                       ": control character " + hex +
                       " (a case file is TOML text: is it the right file?)");
    }
  }
}

CaseFile CaseFile::parse(const std::string& text, const std::string& name,
                         const std::vector<std::string>& overrides) {
  auto impl = std::make_unique<Impl>();
  impl->path = name;
  refuse_control_characters(text, name);
  for (const auto& o : overrides) {
    try {
      refuse_control_characters(o, "--set " + o);
    } catch (const InputError&) {
      throw InputError("--set: control character in '" + o.substr(0, 40) +
                       "' (a value is TOML text)");
    }
  }
  try {
    impl->root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(name + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
  for (const auto& o : overrides) impl->set_override(o);
  impl->refuse_non_finite(impl->root, "");
  return CaseFile(std::move(impl));
}

std::string read_input_file(const std::string& path, const std::string& what,
                            std::size_t max_bytes) {
  // Opened without blocking and judged by fstat of what was opened (no window between a check
  // and the open): opening a FIFO for reading would otherwise wait for a writer forever.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) throw InputError(path + ": cannot open " + what);
    throw InputError(path + ": cannot open " + what + " (" + std::strerror(err) + ")");
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw InputError(path + ": cannot read " + what + " (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "a special file";
    throw InputError(path + ": is " + kind + ", not a regular file: give the " + what + " itself");
  }
  auto too_big = [&](const std::string& size) {
    const std::string cap = max_bytes % 1048576 == 0 ? std::to_string(max_bytes / 1048576) + " MiB"
                                                     : std::to_string(max_bytes) + " bytes";
    return InputError(path + ": " + size + ", more than the " + cap + " a " + what +
                      " may hold (is it the right file?)");
  };
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    throw too_big(std::to_string(st.st_size) + " bytes");
  // Stop as soon as the cap is passed: a file that grows while it is read (or one under /proc
  // that reports size 0) is bounded too.
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path + ": cannot read " + what + " (" + std::strerror(errno) + ")");
    if (n == 0) break;
    text.append(chunk, static_cast<std::size_t>(n));
    if (text.size() > max_bytes) throw too_big("more than " + std::to_string(max_bytes) + " bytes");
  }
  return text;
}

std::vector<NumberPair> read_number_pairs(const std::string& path, const std::string& what) {
  const std::string text = read_input_file(path, what);
  std::vector<NumberPair> rows;
  std::istringstream in(text);
  long line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string at = path + ":" + std::to_string(line_no) + ": ";
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.empty()) continue;
    if (f.size() != 2)
      throw InputError(at + std::to_string(f.size()) + (f.size() == 1 ? " field" : " fields") +
                       ", a row is two numbers (x, y) in a " + what);
    double v[2];
    for (int k = 0; k < 2; ++k) {
      errno = 0;
      char* end = nullptr;
      v[k] = std::strtod(f[k].c_str(), &end);
      if (end == f[k].c_str() || *end != '\0')
        throw InputError(at + "'" + f[k] + "' is not a number (a row is two numbers: x, y)");
      if (std::isnan(v[k]) || (std::isinf(v[k]) && errno != ERANGE))
        throw InputError(at + "'" + f[k] + "' is not a finite number");
      // strtod gives +-HUGE_VAL with ERANGE for 1e400; a denormal underflow (1e-400) is 0 enough.
      if (errno == ERANGE && std::isinf(v[k]))
        throw InputError(at + "'" + f[k] + "' is out of the range of a double (|x| < 1.8e308)");
    }
    rows.push_back({v[0], v[1], line_no});
  }
  return rows;
}

CaseFile CaseFile::load(const std::string& path, const std::vector<std::string>& overrides) {
  return parse(read_input_file(path, "case file"), path, overrides);
}

bool CaseFile::has(const std::string& key) const { return impl_->find(key) != nullptr; }

double CaseFile::get_double(const std::string& key) const {
  auto v = impl_->get<double>(key, "a number");
  if (!v) impl_->missing(key);
  return *v;
}
long CaseFile::get_int(const std::string& key) const {
  auto v = impl_->get<int64_t>(key, "an integer");
  if (!v) impl_->missing(key);
  return static_cast<long>(*v);
}
bool CaseFile::get_bool(const std::string& key) const {
  auto v = impl_->get<bool>(key, "true or false");
  if (!v) impl_->missing(key);
  return *v;
}
std::string CaseFile::get_string(const std::string& key) const {
  auto v = impl_->get<std::string>(key, "a string");
  if (!v) impl_->missing(key);
  return *v;
}

std::vector<double> CaseFile::get_doubles(const std::string& key) const {
  auto v = impl_->get_array(key);
  if (!v) impl_->missing(key);
  return *v;
}

double CaseFile::get_double(const std::string& key, double fallback) const {
  return impl_->get<double>(key, "a number").value_or(fallback);
}
long CaseFile::get_int(const std::string& key, long fallback) const {
  auto v = impl_->get<int64_t>(key, "an integer");
  return v ? static_cast<long>(*v) : fallback;
}
bool CaseFile::get_bool(const std::string& key, bool fallback) const {
  return impl_->get<bool>(key, "true or false").value_or(fallback);
}
std::string CaseFile::get_string(const std::string& key, const std::string& fallback) const {
  return impl_->get<std::string>(key, "a string").value_or(fallback);
}
std::vector<double> CaseFile::get_doubles(const std::string& key,
                                          const std::vector<double>& fallback) const {
  return impl_->get_array(key).value_or(fallback);
}

static std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

double CaseFile::get_positive(const std::string& key) const {
  double v = get_double(key);
  if (!(v > 0)) impl_->fail(key, "= " + format_number(v) + ": must be > 0");
  return v;
}
double CaseFile::get_positive(const std::string& key, double fallback) const {
  double v = get_double(key, fallback);
  if (!(v > 0)) impl_->fail(key, "= " + format_number(v) + ": must be > 0");
  return v;
}

std::vector<double> CaseFile::get_vector(const std::string& key, std::size_t n) const {
  auto v = get_doubles(key);
  if (v.size() != n) impl_->fail(key, "expected " + std::to_string(n) + " numbers");
  return v;
}
std::vector<double> CaseFile::get_vector(const std::string& key, std::size_t n,
                                         const std::vector<double>& fallback) const {
  auto v = get_doubles(key, fallback);
  if (v.size() != n) impl_->fail(key, "expected " + std::to_string(n) + " numbers");
  return v;
}

std::size_t CaseFile::count(const std::string& key) const {
  impl_->used.insert(key + "#count");
  const toml::node* n = impl_->find(key);
  if (!n) return 0;
  const toml::array* a = n->as_array();
  if (!a || !n->is_array_of_tables())
    impl_->fail(key, "expected an array of tables [[" + key + "]]");
  return a->size();
}

void CaseFile::mark_used(const std::string& key) const { impl_->used.insert(key); }

// [limits] belongs to every program of a run: each reads the limits that concern it (the fluid
// its steps, Mach number, gravity, particles; every program the memory), and the others must
// know them too, or a structure would call the fluid's limits unknown keys.
const char* const kLimitKeys[] = {"limits.max_memory_gb", "limits.max_steps",
                                  "limits.max_mach",      "limits.max_gravity",
                                  "limits.min_particles", "limits.max_eta_hours"};

void CaseFile::check_all_used() const {
  for (const char* k : kLimitKeys) impl_->used.insert(k);
  std::vector<Impl::Leaf> unused;
  impl_->collect_unused(impl_->root, "", unused);
  if (unused.empty()) return;
  std::stable_sort(unused.begin(), unused.end(),
                   [](const Impl::Leaf& a, const Impl::Leaf& b) { return a.line < b.line; });
  const std::string& key = unused.front().key;
  std::string msg = impl_->where(key) + ": unknown key '" + key + "'";
  // Suggest the closest key a program did read, which catches most typos.
  std::string best;
  std::size_t best_d = 4;
  const std::string bare = strip_indices(key);
  for (const auto& u : impl_->used) {
    if (u.find('#') != std::string::npos) continue;
    std::size_t d = edit_distance(bare, strip_indices(u));
    if (d < best_d) best_d = d, best = u;
  }
  if (!best.empty()) msg += " (did you mean '" + best + "'?)";
  if (unused.size() > 1) msg += " and " + std::to_string(unused.size() - 1) + " more";
  throw InputError(msg);
}

void CaseFile::check_overrides_used(const std::vector<std::string>& others) const {
  for (const char* k : kLimitKeys) impl_->used.insert(k);
  for (const auto& [key, source] : impl_->override_source) {
    if (impl_->covered(key)) continue;
    const std::string top = split_path(key).front().key;
    if (std::find(others.begin(), others.end(), top) != others.end()) continue;
    std::string msg = source + ": unknown key '" + key + "': nothing read it";
    std::string best;
    std::size_t best_d = 4;
    const std::string bare = strip_indices(key);
    for (const auto& u : impl_->used) {
      if (u.find('#') != std::string::npos) continue;
      const std::size_t d = edit_distance(bare, strip_indices(u));
      if (d < best_d) best_d = d, best = u;
    }
    if (!best.empty()) msg += " (did you mean '" + best + "'?)";
    throw InputError(msg);
  }
}

std::string CaseFile::where(const std::string& key) const { return impl_->where(key); }

void CaseFile::require(bool ok, const std::string& key, const std::string& what) const {
  if (ok) return;
  std::string value;
  if (const toml::node* n = impl_->find(key)) {
    std::ostringstream os;
    n->visit([&](auto&& v) { os << v; });
    value = " = " + os.str();
  }
  throw InputError(impl_->where(key) + ": " + key + value + ": " + what);
}

void CaseFile::missing(const std::string& key) const { impl_->missing(key); }

double CaseFile::memory_limit_bytes() const {
  if (has("limits.max_memory_gb")) return 1e9 * get_positive("limits.max_memory_gb");
  mark_used("limits.max_memory_gb");
  // Half the physical memory: the other half stays for the partner process, the page cache and
  // whatever else the machine runs, so that a scene too big is refused instead of swapping.
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 8e9;  // unknown: a modest machine's half
  return 0.5 * double(pages) * double(page);
}

void CaseFile::check_memory(const std::string& what, double bytes, const std::string& key) const {
  const double limit = memory_limit_bytes();
  if (bytes <= limit) return;
  auto gb = [](double b) {
    std::ostringstream os;
    os.precision(b < 1e10 ? 2 : 3);
    os << b / 1e9;
    return os.str();
  };
  const bool set = has("limits.max_memory_gb");
  throw InputError(where(key) + ": " + what + " need about " + gb(bytes) +
                   " GB, above the limit of " + gb(limit) + " GB (limits.max_memory_gb" +
                   (set ? "" : ", by default half the physical memory") + "); raise " + key +
                   " or the limit");
}

std::string CaseFile::resolved_toml() const {
  std::ostringstream os;
  os << "# resolved case (overrides applied) of " << impl_->path << "\n" << impl_->root << "\n";
  return os.str();
}

std::uint64_t CaseFile::hash() const {
  std::ostringstream os;
  os << impl_->root;
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : os.str()) h = (h ^ c) * 1099511628211ull;
  return h;
}

const std::string& CaseFile::path() const { return impl_->path; }

}  // namespace fsi
