// Encoding and decoding of the messages of protocol.hpp, byte for byte as interface/PROTOCOL.md
// specifies them (little-endian on every host). Decoders check every length and throw FormatError
// with a message that says what was wrong; they never read past the buffer they are given.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "fsi_interface/protocol.hpp"

namespace fsi::wire {

/// A message that does not follow the protocol (truncated, bad magic, wrong sizes).
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && \
    __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
constexpr bool kBigEndianHost = true;
#else
constexpr bool kBigEndianHost = false;
#endif

template <class T>
inline void store(unsigned char* p, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (kBigEndianHost) std::reverse(b, b + sizeof(T));
  std::memcpy(p, b, sizeof(T));
}
template <class T>
inline T load(const unsigned char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (kBigEndianHost) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}
// Arrays of doubles: one memcpy on little-endian hosts (the bulk of every step's traffic).
inline void store_doubles(unsigned char* p, const double* v, std::size_t n) {
  if (!kBigEndianHost) {
    std::memcpy(p, v, n * sizeof(double));
  } else {
    for (std::size_t i = 0; i < n; ++i) store(p + 8 * i, v[i]);
  }
}
inline void load_doubles(double* v, const unsigned char* p, std::size_t n) {
  if (!kBigEndianHost) {
    std::memcpy(v, p, n * sizeof(double));
  } else {
    for (std::size_t i = 0; i < n; ++i) v[i] = load<double>(p + 8 * i);
  }
}
}  // namespace detail

/// Index of the first NaN or infinity in v[0..n), or n when all are finite. This is the slow,
/// exact search: the hot path copies and checks in one pass (copy_doubles_checked) and calls it
/// only to name the offending node once a non-finite value was seen.
inline std::size_t first_non_finite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return i;
  return n;
}

namespace detail {
// A double is NaN or infinite exactly when its 11 exponent bits are all ones. Adding one unit of
// the exponent's lowest bit to the masked exponent then carries into bit 63, which no finite value
// reaches: OR-ing these sums over an array and testing bit 63 checks the whole array with integer
// and/add/or only, which compilers vectorise (the early-exit isfinite loop is scalar).
constexpr std::uint64_t kExponentBits = 0x7FF0000000000000ull;
constexpr std::uint64_t kExponentLsb = 0x0010000000000000ull;
inline std::uint64_t non_finite_flag(std::uint64_t bits) {
  return (bits & kExponentBits) + kExponentLsb;
}
}  // namespace detail

namespace detail {
#if defined(__GNUC__) || defined(__clang__)
#define FSI_WIRE_RESTRICT __restrict
#define FSI_WIRE_INLINE inline __attribute__((always_inline))
#else
#define FSI_WIRE_RESTRICT
#define FSI_WIRE_INLINE inline
#endif
// One pass: load each value's bits, store them, fold their flag. The plain loop over a single
// flag word is what the loop vectoriser handles (restrict: the copy does not overlap).
FSI_WIRE_INLINE bool copy_checked_loop(unsigned char* FSI_WIRE_RESTRICT d,
                                       const unsigned char* FSI_WIRE_RESTRICT s, std::size_t n) {
  std::uint64_t flags = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t b;
    std::memcpy(&b, s + 8 * i, 8);
    std::memcpy(d + 8 * i, &b, 8);
    flags |= non_finite_flag(b);
  }
  return (flags >> 63) == 0;
}
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
// The same loop compiled for AVX2 (32-byte vectors), taken when the CPU has it: a build for
// generic x86-64 would otherwise check 2 values per instruction instead of 4.
#define FSI_WIRE_AVX2_PATH 1
__attribute__((target("avx2"))) inline bool copy_checked_avx2(
    unsigned char* FSI_WIRE_RESTRICT d, const unsigned char* FSI_WIRE_RESTRICT s, std::size_t n) {
  return copy_checked_loop(d, s, n);
}
#endif
}  // namespace detail

/// Copies n doubles from `src` to `dst` (either may be a wire buffer: the bytes are the
/// little-endian doubles on every little-endian host) and returns whether every value is finite,
/// both in one pass over the data: the copy the message needs anyway doubles as the NaN check.
/// The regions must not overlap.
inline bool copy_doubles_checked(void* dst, const void* src, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
#ifdef FSI_WIRE_AVX2_PATH
  if (__builtin_cpu_supports("avx2")) return detail::copy_checked_avx2(d, s, n);
#endif
  return detail::copy_checked_loop(d, s, n);
}

namespace detail {
// Wire <-> host arrays of doubles with the finiteness check fused into the copy.
inline bool store_doubles_checked(unsigned char* p, const double* v, std::size_t n) {
  if (!kBigEndianHost) return copy_doubles_checked(p, v, n);
  store_doubles(p, v, n);
  return first_non_finite(v, n) == n;
}
inline bool load_doubles_checked(double* v, const unsigned char* p, std::size_t n) {
  if (!kBigEndianHost) return copy_doubles_checked(v, p, n);
  load_doubles(v, p, n);
  return first_non_finite(v, n) == n;
}
}  // namespace detail

constexpr std::size_t kMaxNameBytes = 4096;
constexpr std::size_t kMaxTextBytes = 65536;

inline void encode_header(unsigned char* p, const Header& h) {
  detail::store(p + 0, h.magic);
  detail::store(p + 4, h.version);
  detail::store(p + 6, h.type);
  detail::store(p + 8, h.step);
  detail::store(p + 16, h.time);
  detail::store(p + 24, h.dt);
  detail::store(p + 32, h.payload_bytes);
  detail::store(p + 40, h.sequence);
}

/// Decodes and checks the framing (size, magic, payload length, type). The version is returned,
/// not checked: the caller compares it so that its message can name both sides' versions.
inline Header decode_header(const unsigned char* p, std::size_t size) {
  if (size < kHeaderBytes)
    throw FormatError("truncated message: " + std::to_string(size) + " bytes, a header has " +
                      std::to_string(kHeaderBytes));
  Header h;
  h.magic = detail::load<std::uint32_t>(p + 0);
  h.version = detail::load<std::uint16_t>(p + 4);
  h.type = detail::load<std::uint16_t>(p + 6);
  h.step = detail::load<std::uint64_t>(p + 8);
  h.time = detail::load<double>(p + 16);
  h.dt = detail::load<double>(p + 24);
  h.payload_bytes = detail::load<std::uint64_t>(p + 32);
  h.sequence = detail::load<std::uint64_t>(p + 40);
  if (h.magic != kMagic) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "bad magic 0x%08x (expected 0x%08x, \"FSIC\")",
                  static_cast<unsigned>(h.magic), static_cast<unsigned>(kMagic));
    throw FormatError(buf);
  }
  if (h.payload_bytes != size - kHeaderBytes)
    throw FormatError("header announces " + std::to_string(h.payload_bytes) +
                      " payload bytes, message has " + std::to_string(size - kHeaderBytes));
  if (!is_known_type(h.type)) throw FormatError("unknown message type " + std::to_string(h.type));
  if (!std::isfinite(h.time) || !std::isfinite(h.dt))
    throw FormatError("non-finite time or dt in the header");
  return h;
}

// ---- handshake (hello / welcome) ----

inline std::vector<unsigned char> encode_handshake(Header h, const Handshake& hs, bool with_cells) {
  const std::size_t name = std::min(hs.solver.size(), kMaxNameBytes);
  const std::size_t cells = with_cells ? hs.cells.size() : 0;
  const std::size_t payload = 68 + name + 4 * cells;
  std::vector<unsigned char> out(kHeaderBytes + payload);
  h.payload_bytes = payload;
  encode_header(out.data(), h);
  unsigned char* p = out.data() + kHeaderBytes;
  detail::store(p + 0, hs.units);
  detail::store(p + 4, hs.node_count);
  detail::store(p + 8, hs.cell_count);
  detail::store(p + 12, hs.exchange_every);
  detail::store(p + 16, hs.case_hash);
  detail::store(p + 24, hs.layout_hash);
  detail::store(p + 32, hs.own_dt);
  detail::store(p + 40, hs.end_time);
  detail::store(p + 48, hs.start_step);
  detail::store(p + 56, hs.dimension);
  detail::store(p + 60, hs.capabilities);
  detail::store(p + 64, static_cast<std::uint32_t>(name));
  std::memcpy(p + 68, hs.solver.data(), name);
  for (std::size_t i = 0; i < cells; ++i) detail::store(p + 68 + name + 4 * i, hs.cells[i]);
  return out;
}

inline Handshake decode_handshake(const unsigned char* p, std::size_t size, bool with_cells) {
  if (size < 68)
    throw FormatError("truncated handshake: " + std::to_string(size) +
                      " payload bytes, at least 68");
  Handshake hs;
  hs.units = detail::load<std::uint32_t>(p + 0);
  hs.node_count = detail::load<std::uint32_t>(p + 4);
  hs.cell_count = detail::load<std::uint32_t>(p + 8);
  hs.exchange_every = detail::load<std::uint32_t>(p + 12);
  hs.case_hash = detail::load<std::uint64_t>(p + 16);
  hs.layout_hash = detail::load<std::uint64_t>(p + 24);
  hs.own_dt = detail::load<double>(p + 32);
  hs.end_time = detail::load<double>(p + 40);
  hs.start_step = detail::load<std::uint64_t>(p + 48);
  hs.dimension = detail::load<std::uint32_t>(p + 56);
  if (nodes_per_cell(hs.dimension) == 0)
    throw FormatError("handshake dimension " + std::to_string(hs.dimension) + " (2 or 3)");
  hs.capabilities = detail::load<std::uint32_t>(p + 60);
  const std::uint32_t name = detail::load<std::uint32_t>(p + 64);
  if (name > kMaxNameBytes || 68 + static_cast<std::size_t>(name) > size)
    throw FormatError("handshake solver name of " + std::to_string(name) +
                      " bytes does not fit the payload of " + std::to_string(size));
  hs.solver.assign(reinterpret_cast<const char*>(p + 68), name);
  const std::size_t rest = size - 68 - name;
  const std::size_t npc = nodes_per_cell(hs.dimension);
  const std::size_t expected = with_cells ? 4 * npc * static_cast<std::size_t>(hs.cell_count) : 0;
  if (rest != expected)
    throw FormatError("handshake carries " + std::to_string(rest) + " connectivity bytes, " +
                      std::to_string(hs.cell_count) + " cells need " + std::to_string(expected));
  if (with_cells) {
    hs.cells.resize(npc * static_cast<std::size_t>(hs.cell_count));
    for (std::size_t i = 0; i < hs.cells.size(); ++i)
      hs.cells[i] = detail::load<std::uint32_t>(p + 68 + name + 4 * i);
  }
  return hs;
}

// ---- state: structure -> fluid. Payload: node_count u32, reserved u32 (0), positions 3N f64,
// velocities 3N f64 (x0 y0 z0 x1 ...). ----

inline std::size_t state_message_bytes(std::uint32_t n) {
  return kHeaderBytes + 8 + 48 * std::size_t(n);
}

/// Writes the whole message (state_message_bytes(n)) to `msg`. With `all_finite`, also sets it to
/// whether every position and velocity is finite, checked while copying (no second pass).
inline void encode_state(unsigned char* msg, Header h, const double* x, const double* v,
                         std::uint32_t n, bool* all_finite = nullptr) {
  h.payload_bytes = state_message_bytes(n) - kHeaderBytes;
  encode_header(msg, h);
  unsigned char* p = msg + kHeaderBytes;
  detail::store(p + 0, n);
  detail::store(p + 4, std::uint32_t(0));
  const std::size_t n3 = 3 * std::size_t(n);
  if (all_finite) {
    const bool fx = detail::store_doubles_checked(p + 8, x, n3);
    const bool fv = detail::store_doubles_checked(p + 8 + 8 * n3, v, n3);
    *all_finite = fx && fv;
  } else {
    detail::store_doubles(p + 8, x, n3);
    detail::store_doubles(p + 8 + 8 * n3, v, n3);
  }
}

/// Throws FormatError unless the payload holds exactly `n` nodes. With `all_finite`, also sets it
/// to whether every value copied out is finite, checked while copying (no second pass).
inline void decode_state(const unsigned char* p, std::size_t size, std::uint32_t n, double* x,
                         double* v, bool* all_finite = nullptr) {
  if (size < 8) throw FormatError("truncated state: " + std::to_string(size) + " payload bytes");
  const std::uint32_t got = detail::load<std::uint32_t>(p);
  if (got != n)
    throw FormatError("state for " + std::to_string(got) + " nodes, the interface has " +
                      std::to_string(n));
  if (size != 8 + 48 * std::size_t(n))
    throw FormatError("state payload of " + std::to_string(size) + " bytes, " + std::to_string(n) +
                      " nodes need " + std::to_string(8 + 48 * std::size_t(n)));
  const std::size_t n3 = 3 * std::size_t(n);
  if (all_finite) {
    const bool fx = detail::load_doubles_checked(x, p + 8, n3);
    const bool fv = detail::load_doubles_checked(v, p + 8 + 8 * n3, n3);
    *all_finite = fx && fv;
  } else {
    detail::load_doubles(x, p + 8, n3);
    detail::load_doubles(v, p + 8 + 8 * n3, n3);
  }
}

// ---- forces: fluid -> structure. Payload: node_count u32, fluid_steps u32 (fluid steps in the
// window; bit 31 kCheckpointRequest, bit 30 kRepeatWindow), forces 3N f64 (N, time average over
// the window). ----

inline std::size_t forces_message_bytes(std::uint32_t n) {
  return kHeaderBytes + 8 + 24 * std::size_t(n);
}

/// Writes the whole message (forces_message_bytes(n)) to `msg`; `all_finite` as in encode_state.
inline void encode_forces(unsigned char* msg, Header h, const double* f, std::uint32_t n,
                          std::uint32_t fluid_steps, bool* all_finite = nullptr,
                          bool checkpoint = false, bool repeat = false) {
  h.payload_bytes = forces_message_bytes(n) - kHeaderBytes;
  encode_header(msg, h);
  unsigned char* p = msg + kHeaderBytes;
  detail::store(p + 0, n);
  detail::store(p + 4, (fluid_steps & ~kFluidStepsFlags) | (checkpoint ? kCheckpointRequest : 0u) |
                           (repeat ? kRepeatWindow : 0u));
  if (all_finite)
    *all_finite = detail::store_doubles_checked(p + 8, f, 3 * std::size_t(n));
  else
    detail::store_doubles(p + 8, f, 3 * std::size_t(n));
}

/// Returns fluid_steps; throws FormatError unless the payload holds exactly `n` nodes;
/// `all_finite` as in decode_state; `checkpoint`: the checkpoint request; `repeat`: the
/// forces redo the window (kRepeatWindow).
inline std::uint32_t decode_forces(const unsigned char* p, std::size_t size, std::uint32_t n,
                                   double* f, bool* all_finite = nullptr,
                                   bool* checkpoint = nullptr, bool* repeat = nullptr) {
  if (size < 8) throw FormatError("truncated forces: " + std::to_string(size) + " payload bytes");
  const std::uint32_t got = detail::load<std::uint32_t>(p);
  if (got != n)
    throw FormatError("forces for " + std::to_string(got) + " nodes, the interface has " +
                      std::to_string(n));
  if (size != 8 + 24 * std::size_t(n))
    throw FormatError("forces payload of " + std::to_string(size) + " bytes, " + std::to_string(n) +
                      " nodes need " + std::to_string(8 + 24 * std::size_t(n)));
  if (all_finite)
    *all_finite = detail::load_doubles_checked(f, p + 8, 3 * std::size_t(n));
  else
    detail::load_doubles(f, p + 8, 3 * std::size_t(n));
  const std::uint32_t word = detail::load<std::uint32_t>(p + 4);
  if (checkpoint) *checkpoint = (word & kCheckpointRequest) != 0;
  if (repeat) *repeat = (word & kRepeatWindow) != 0;
  return word & ~kFluidStepsFlags;
}

// ---- goodbye / error: code u32 (goodbye: 0 = finished, 1 = interrupted), length u32, UTF-8 text.

inline std::vector<unsigned char> encode_text(Header h, std::uint32_t code,
                                              const std::string& text) {
  const std::size_t len = std::min(text.size(), kMaxTextBytes);
  std::vector<unsigned char> out(kHeaderBytes + 8 + len);
  h.payload_bytes = 8 + len;
  encode_header(out.data(), h);
  detail::store(out.data() + kHeaderBytes, code);
  detail::store(out.data() + kHeaderBytes + 4, static_cast<std::uint32_t>(len));
  std::memcpy(out.data() + kHeaderBytes + 8, text.data(), len);
  return out;
}

inline std::string decode_text(const unsigned char* p, std::size_t size, std::uint32_t* code) {
  if (size < 8) throw FormatError("truncated text message: " + std::to_string(size) + " bytes");
  const std::uint32_t len = detail::load<std::uint32_t>(p + 4);
  if (len > kMaxTextBytes || 8 + std::size_t(len) != size)
    throw FormatError("text of " + std::to_string(len) + " bytes in a payload of " +
                      std::to_string(size));
  if (code) *code = detail::load<std::uint32_t>(p);
  return std::string(reinterpret_cast<const char*>(p + 8), len);
}

inline std::vector<unsigned char> encode_empty(Header h) {
  std::vector<unsigned char> out(kHeaderBytes);
  h.payload_bytes = 0;
  encode_header(out.data(), h);
  return out;
}

}  // namespace fsi::wire
