// A program's state as named arrays: what a checkpoint holds (fsi/checkpoint.hpp writes it as
// HDF5, one dataset per name; "a/b" names make groups). Header-only and free of HDF5, so that
// solver libraries that must not see HDF5 (fluid_mps_core) can fill and read one.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "fsi/error.hpp"

namespace fsi {

class State {
 public:
  using Value = std::variant<std::vector<double>, std::vector<std::int64_t>,
                             std::vector<std::int32_t>, std::vector<std::uint8_t>, std::string>;

  void put(const std::string& key, std::vector<double> v) { items_[key] = std::move(v); }
  void put(const std::string& key, std::vector<std::int64_t> v) { items_[key] = std::move(v); }
  void put(const std::string& key, std::vector<std::int32_t> v) { items_[key] = std::move(v); }
  void put(const std::string& key, std::vector<std::uint8_t> v) { items_[key] = std::move(v); }
  void put_text(const std::string& key, std::string v) { items_[key] = std::move(v); }
  void put_real(const std::string& key, double v) { put(key, std::vector<double>{v}); }
  void put_int(const std::string& key, std::int64_t v) { put(key, std::vector<std::int64_t>{v}); }

  bool has(const std::string& key) const { return items_.count(key) != 0; }

  /// The array stored under `key`; InputError naming the file and key when it is missing or of
  /// another type (a checkpoint written by another program or version).
  template <class T>
  const std::vector<T>& get(const std::string& key) const {
    const auto* v = std::get_if<std::vector<T>>(&find(key));
    if (!v) throw InputError(source + ": checkpoint entry " + key + " has the wrong type");
    return *v;
  }
  /// Same, and the array must have `n` entries.
  template <class T>
  const std::vector<T>& get(const std::string& key, std::size_t n) const {
    const auto& v = get<T>(key);
    if (v.size() != n)
      throw InputError(source + ": checkpoint entry " + key + " has " + std::to_string(v.size()) +
                       " values, expected " + std::to_string(n));
    return v;
  }
  double real(const std::string& key) const { return get<double>(key, 1)[0]; }
  std::int64_t integer(const std::string& key) const { return get<std::int64_t>(key, 1)[0]; }
  const std::string& text(const std::string& key) const {
    const auto* v = std::get_if<std::string>(&find(key));
    if (!v) throw InputError(source + ": checkpoint entry " + key + " has the wrong type");
    return *v;
  }

  const std::map<std::string, Value>& items() const { return items_; }
  std::map<std::string, Value>& items() { return items_; }
  /// Where the state came from (a file name), for messages.
  std::string source = "checkpoint";

 private:
  const Value& find(const std::string& key) const {
    const auto it = items_.find(key);
    if (it == items_.end())
      throw InputError(source + ": checkpoint has no entry " + key +
                       " (written by another version, or not a checkpoint of this program)");
    return it->second;
  }
  std::map<std::string, Value> items_;
};

}  // namespace fsi
