#include "fsi/output.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "fsi/error.hpp"

namespace fsi {

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(dir + ": cannot create output folder (" + ec.message() + ")");
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError(tmp + ": cannot write");
    out << text;
    if (!out) throw RunError(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RunError(path + ": cannot replace (" + ec.message() + ")");
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : out_(path, std::ios::trunc), columns_(columns), path_(path) {
  if (!out_) throw InputError(path + ": cannot write");
  for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n";
  out_.flush();
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns,
                     std::uint64_t resume_bytes)
    : columns_(columns), path_(path) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot continue it on restart (" + ec.message() + ")");
  if (size < resume_bytes)
    throw InputError(path + ": " + std::to_string(size) + " bytes, shorter than the " +
                     std::to_string(resume_bytes) + " the checkpoint recorded");
  {
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    if (first != header)
      throw InputError(path + ": its columns differ from this run's (" + first + ")");
  }
  std::filesystem::resize_file(path, resume_bytes, ec);
  if (ec) throw InputError(path + ": cannot truncate to the checkpoint (" + ec.message() + ")");
  out_.open(path, std::ios::app);
  if (!out_) throw InputError(path + ": cannot write");
}

std::uint64_t CsvWriter::bytes() {
  out_.flush();
  return static_cast<std::uint64_t>(out_.tellp());
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw RunError(path_ + ": row of " + std::to_string(values.size()) + " values for " +
                   std::to_string(columns_.size()) + " columns");
  char buf[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g", values[i]);
    out_ << (i ? "," : "") << buf;
  }
  out_ << "\n";
  out_.flush();
}

Json& Json::set(const std::string& key, Value v) {
  for (auto& kv : items_)
    if (kv.first == key) {
      kv.second = std::move(v);
      return *this;
    }
  items_.emplace_back(key, std::move(v));
  return *this;
}

bool Json::has(const std::string& key) const {
  for (const auto& kv : items_)
    if (kv.first == key) return true;
  return false;
}

const Json::Value& Json::at(const std::string& key) const {
  for (const auto& kv : items_)
    if (kv.first == key) return kv.second;
  throw RunError("summary has no key " + key);
}

namespace {
void escape(std::string& out, const std::string& s) {
  out += '"';
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}
void number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";  // JSON has no NaN; a missing figure reads as null
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  out += buf;
}
}  // namespace

void Json::dump_to(std::string& out, int indent, int level) const {
  const std::string pad(static_cast<std::size_t>(indent * (level + 1)), ' ');
  out += "{";
  bool first = true;
  for (const auto& [key, value] : items_) {
    out += first ? "\n" : ",\n";
    first = false;
    out += pad;
    escape(out, key);
    out += ": ";
    std::visit(
        [&](auto&& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::nullptr_t>)
            out += "null";
          else if constexpr (std::is_same_v<T, bool>)
            out += v ? "true" : "false";
          else if constexpr (std::is_same_v<T, std::int64_t>)
            out += std::to_string(v);
          else if constexpr (std::is_same_v<T, double>)
            number(out, v);
          else if constexpr (std::is_same_v<T, std::string>)
            escape(out, v);
          else if constexpr (std::is_same_v<T, Json>)
            v.dump_to(out, indent, level + 1);
          else {
            out += "[";
            for (std::size_t i = 0; i < v.size(); ++i) {
              if (i) out += ", ";
              number(out, v[i]);
            }
            out += "]";
          }
        },
        value);
  }
  if (!first) out += "\n" + std::string(static_cast<std::size_t>(indent * level), ' ');
  out += "}";
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  out += "\n";
  return out;
}

void write_summary(const std::string& dir, const Json& summary) {
  write_file_atomic(dir + "/summary.json", summary.dump());
}

double wall_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Progress::Progress(std::string label, double end_time, double interval_s)
    : label_(std::move(label)),
      end_time_(end_time),
      interval_s_(interval_s),
      start_(wall_seconds()),
      last_print_(start_) {}

double Progress::elapsed() const { return wall_seconds() - start_; }

void Progress::update(std::int64_t step, double t) {
  const double now = wall_seconds();
  if (first_) {
    first_ = false, step0_ = step, t0_ = t, start_ = now, last_print_ = now;
    return;
  }
  if (now - last_print_ < interval_s_) return;
  last_print_ = now;
  const double el = now - start_;
  const double frac = end_time_ > 0 ? t / end_time_ : 0;
  const double eta = t > t0_ ? el * (end_time_ - t) / (t - t0_) : 0;
  std::fprintf(stderr, "%s: step %lld  t = %.4f / %.4f s  (%.1f%%)  %.1f steps/s  ETA %.0f s\n",
               label_.c_str(), static_cast<long long>(step), t, end_time_, 100 * frac,
               el > 0 ? (step - step0_) / el : 0.0, eta);
}

}  // namespace fsi
