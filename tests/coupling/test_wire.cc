// The wire contract (interface/PROTOCOL.md): byte layout, round trips, and decoders that reject
// every malformed buffer with FormatError and nothing worse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <random>

#include "fsi/case_file.hpp"
#include "fsi/coupling/force_window.hpp"
#include "fsi/coupling/layout.hpp"
#include "fsi/coupling/settings.hpp"
#include "fsi/error.hpp"
#include "fsi_interface/wire.hpp"

using namespace fsi;
using namespace fsi::wire;

TEST(Wire, HeaderBytesAreLittleEndianAtDocumentedOffsets) {
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::forces);
  h.step = 0x0102030405060708ull;
  h.time = 1.5;
  h.dt = -2.0;
  h.payload_bytes = 0;
  h.sequence = 0x1122334455667788ull;
  unsigned char b[kHeaderBytes];
  encode_header(b, h);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(b), 4), "FSIC");
  EXPECT_EQ(b[4], kProtocolVersion & 0xff);
  EXPECT_EQ(b[5], kProtocolVersion >> 8);
  EXPECT_EQ(b[6], 4);  // forces
  EXPECT_EQ(b[7], 0);
  EXPECT_EQ(b[8], 0x08);  // step, least significant byte first
  EXPECT_EQ(b[15], 0x01);
  // 1.5 = 0x3FF8000000000000
  EXPECT_EQ(b[16 + 7], 0x3f);
  EXPECT_EQ(b[16 + 6], 0xf8);
  EXPECT_EQ(b[40], 0x88);
  EXPECT_EQ(b[47], 0x11);
  Header d = decode_header(b, kHeaderBytes);
  EXPECT_EQ(d.step, h.step);
  EXPECT_EQ(d.time, 1.5);
  EXPECT_EQ(d.dt, -2.0);
  EXPECT_EQ(d.sequence, h.sequence);
}

TEST(Wire, HeaderRejectsTruncationBadMagicLengthTypeAndNaN) {
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::heartbeat);
  auto m = encode_empty(h);
  for (std::size_t n = 0; n < kHeaderBytes; ++n)
    EXPECT_THROW(decode_header(m.data(), n), FormatError);
  auto bad = m;
  bad[0] = 'X';
  EXPECT_THROW(decode_header(bad.data(), bad.size()), FormatError);
  bad = m;
  bad.push_back(0);  // one byte more than announced
  EXPECT_THROW(decode_header(bad.data(), bad.size()), FormatError);
  bad = m;
  bad[6] = 99;
  EXPECT_THROW(decode_header(bad.data(), bad.size()), FormatError);
  Header nan = h;
  nan.time = std::nan("");
  auto n = encode_empty(nan);
  EXPECT_THROW(decode_header(n.data(), n.size()), FormatError);
  try {
    decode_header(m.data(), 10);
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(Wire, HandshakeRoundTripAndEveryTruncationRefused) {
  Handshake hs;
  hs.node_count = 27;
  hs.cell_count = 2;
  hs.exchange_every = 4;
  hs.case_hash = 0xdeadbeefcafef00dull;
  hs.own_dt = 1e-4;
  hs.end_time = 2.5;
  hs.start_step = 0x123456789ull;  // a restart's exchange (version 2)
  hs.solver = "structure_rigid";
  hs.cells = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 26};
  hs.layout_hash = layout_hash(hs.node_count, hs.cells);
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::hello);
  auto m = encode_handshake(h, hs, true);
  Header d = decode_header(m.data(), m.size());
  Handshake r = decode_handshake(m.data() + kHeaderBytes, d.payload_bytes, true);
  EXPECT_EQ(r.node_count, 27u);
  EXPECT_EQ(r.cell_count, 2u);
  EXPECT_EQ(r.exchange_every, 4u);
  EXPECT_EQ(r.case_hash, hs.case_hash);
  EXPECT_EQ(r.layout_hash, hs.layout_hash);
  EXPECT_EQ(r.own_dt, 1e-4);
  EXPECT_EQ(r.end_time, 2.5);
  EXPECT_EQ(r.start_step, hs.start_step);
  EXPECT_EQ(r.solver, "structure_rigid");
  EXPECT_EQ(r.cells, hs.cells);
  for (std::size_t n = 0; n < d.payload_bytes; ++n)
    EXPECT_THROW(decode_handshake(m.data() + kHeaderBytes, n, true), FormatError) << n;
  // A welcome carries no connectivity: decoding it as a hello (or the reverse) fails.
  auto w = encode_handshake(h, hs, false);
  EXPECT_THROW(decode_handshake(w.data() + kHeaderBytes, w.size() - kHeaderBytes, true),
               FormatError);
  EXPECT_NO_THROW(decode_handshake(w.data() + kHeaderBytes, w.size() - kHeaderBytes, false));
}

TEST(Wire, PlaneHandshakeCarriesTheDimensionAndQuadrilaterals) {
  // Version 3: dimension at payload offset 56 (u32); version 4: the capabilities at 60, the
  // name's length at 64, the name at 68, then 4 node indices per cell in 2D.
  EXPECT_EQ(kProtocolVersion, 4);
  EXPECT_EQ(nodes_per_cell(3), 8u);
  EXPECT_EQ(nodes_per_cell(2), 4u);
  EXPECT_EQ(nodes_per_cell(1), 0u);
  Handshake hs;
  hs.dimension = 2;
  hs.node_count = 6;
  hs.cell_count = 2;
  hs.solver = "ab";
  hs.cells = {0, 1, 4, 3, 1, 2, 5, 4};  // two quadrilaterals side by side
  hs.layout_hash = layout_hash(hs.node_count, hs.cells, 4);
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::hello);
  auto m = encode_handshake(h, hs, true);
  ASSERT_EQ(m.size(), kHeaderBytes + 68 + 2 + 4 * 8);
  const unsigned char* p = m.data() + kHeaderBytes;
  EXPECT_EQ(p[56], 2);
  EXPECT_EQ(p[57] | p[58] | p[59], 0);
  EXPECT_EQ(p[60] | p[61] | p[62] | p[63], 0);  // capabilities (none declared)
  EXPECT_EQ(p[64], 2);                          // name length
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(p + 68), 2), "ab");
  EXPECT_EQ(p[70 + 4 * 2], 4);  // the third index of the first cell
  Handshake r = decode_handshake(p, m.size() - kHeaderBytes, true);
  EXPECT_EQ(r.dimension, 2u);
  EXPECT_EQ(r.capabilities, 0u);
  hs.capabilities = kCanRepeatWindow;  // the implicit scheme's capability round-trips
  auto mc = encode_handshake(h, hs, true);
  EXPECT_EQ(mc[kHeaderBytes + 60], 1);
  EXPECT_EQ(decode_handshake(mc.data() + kHeaderBytes, mc.size() - kHeaderBytes, true).capabilities,
            kCanRepeatWindow);
  EXPECT_EQ(r.cells, hs.cells);
  // The same connectivity read as hexahedra is one cell: another hash.
  EXPECT_NE(layout_hash(6, hs.cells, 4), layout_hash(6, hs.cells, 8));
  // A dimension other than 2 or 3 is a malformed handshake.
  for (const unsigned char bad : {0, 1, 4, 255}) {
    auto b = m;
    b[kHeaderBytes + 56] = bad;
    EXPECT_THROW(decode_handshake(b.data() + kHeaderBytes, b.size() - kHeaderBytes, true),
                 FormatError)
        << int(bad);
  }
  // A 3D reading of a 2D hello needs twice the connectivity: refused, not misread.
  auto b = m;
  b[kHeaderBytes + 56] = 3;
  EXPECT_THROW(decode_handshake(b.data() + kHeaderBytes, b.size() - kHeaderBytes, true),
               FormatError);
}

TEST(Layout, PlaneLayoutIsQuadrilateralsOfFour) {
  coupling::InterfaceLayout l;
  l.dimension = 2;
  l.node_count = 6;
  l.cells = {0, 1, 4, 3, 1, 2, 5, 4};
  EXPECT_EQ(l.nodes_per_cell(), 4u);
  EXPECT_EQ(l.cell_count(), 2u);
  EXPECT_EQ(l.hash(), layout_hash(6, l.cells, 4));
  EXPECT_NO_THROW(l.check("structure"));
  auto m = l;
  m.cells.resize(6);
  EXPECT_THROW(m.check("structure"), RunError);  // not a multiple of 4
  m = l;
  m.cells.resize(4);  // one quadrilateral: a valid 2D layout, not a 3D one
  EXPECT_NO_THROW(m.check("structure"));
  m.dimension = 3;
  EXPECT_THROW(m.check("structure"), RunError);
  m = l;
  m.dimension = 1;
  EXPECT_THROW(m.check("structure"), RunError);
}

TEST(Wire, StateAndForcesRoundTripBitForBit) {
  const std::uint32_t n = 100;
  std::vector<double> x(3 * n), v(3 * n), f(3 * n);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (auto* a : {&x, &v, &f})
    for (double& e : *a) e = u(rng);
  x[5] = -0.0;
  x[6] = 4.9e-324;  // a denormal survives too
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::state);
  h.step = 41;
  h.time = 0.123;
  std::vector<unsigned char> m(state_message_bytes(n));
  encode_state(m.data(), h, x.data(), v.data(), n);
  Header d = decode_header(m.data(), m.size());
  EXPECT_EQ(d.step, 41u);
  std::vector<double> x2(3 * n), v2(3 * n);
  decode_state(m.data() + kHeaderBytes, d.payload_bytes, n, x2.data(), v2.data());
  EXPECT_EQ(0, std::memcmp(x.data(), x2.data(), 8 * x.size()));
  EXPECT_EQ(0, std::memcmp(v.data(), v2.data(), 8 * v.size()));
  EXPECT_THROW(decode_state(m.data() + kHeaderBytes, d.payload_bytes, n + 1, x2.data(), v2.data()),
               FormatError);
  EXPECT_THROW(decode_state(m.data() + kHeaderBytes, d.payload_bytes - 8, n, x2.data(), v2.data()),
               FormatError);

  h.type = static_cast<std::uint16_t>(MessageType::forces);
  std::vector<unsigned char> fm(forces_message_bytes(n));
  encode_forces(fm.data(), h, f.data(), n, 5);
  std::vector<double> f2(3 * n);
  EXPECT_EQ(decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data()), 5u);
  EXPECT_EQ(0, std::memcmp(f.data(), f2.data(), 8 * f.size()));
  // The checkpoint request rides on the top bit of fluid_steps (version 2).
  bool ckpt = true;
  encode_forces(fm.data(), h, f.data(), n, 5, nullptr, false);
  decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), nullptr, &ckpt);
  EXPECT_FALSE(ckpt);
  encode_forces(fm.data(), h, f.data(), n, 5, nullptr, true);
  EXPECT_EQ(decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), nullptr,
                          &ckpt),
            5u);
  EXPECT_TRUE(ckpt);
  // The repeat flag rides on bit 30 (version 4), independent of the checkpoint bit, and neither
  // flag leaks into the step count.
  bool repeat = false;
  encode_forces(fm.data(), h, f.data(), n, 7, nullptr, false, true);
  EXPECT_EQ(decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), nullptr,
                          &ckpt, &repeat),
            7u);
  EXPECT_TRUE(repeat);
  EXPECT_FALSE(ckpt);
  encode_forces(fm.data(), h, f.data(), n, 7, nullptr, true, false);
  decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), nullptr, &ckpt,
                &repeat);
  EXPECT_FALSE(repeat);
  EXPECT_TRUE(ckpt);
  EXPECT_THROW(decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes - 1, n, f2.data()),
               FormatError);
}

TEST(Wire, TextMessages) {
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::error);
  auto m = encode_text(h, 3, "fluid: NaN at particle 7");
  std::uint32_t code = 0;
  EXPECT_EQ(decode_text(m.data() + kHeaderBytes, m.size() - kHeaderBytes, &code),
            "fluid: NaN at particle 7");
  EXPECT_EQ(code, 3u);
  EXPECT_THROW(decode_text(m.data() + kHeaderBytes, m.size() - kHeaderBytes - 1, &code),
               FormatError);
}

// Random buffers, some with a valid header in front: every decoder either succeeds or throws
// FormatError; nothing else escapes and (under the sanitizers too) nothing reads out of bounds.
TEST(Wire, DecoderFuzz) {
  std::mt19937_64 rng(12345);
  std::vector<double> scratch(3 * 64);
  int accepted = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<unsigned char> b(rng() % 200);
    for (auto& c : b) c = static_cast<unsigned char>(rng());
    if (b.size() >= kHeaderBytes && rng() % 2) {
      Header h;
      h.type = static_cast<std::uint16_t>(1 + rng() % 8);
      h.payload_bytes = rng() % 3 ? b.size() - kHeaderBytes : rng();
      encode_header(b.data(), h);
    }
    try {
      Header h = decode_header(b.data(), b.size());
      const unsigned char* p = b.data() + kHeaderBytes;
      const std::size_t n = b.size() - kHeaderBytes;
      const std::uint32_t nodes = static_cast<std::uint32_t>(rng() % 4);
      switch (static_cast<MessageType>(h.type)) {
        case MessageType::hello:
          decode_handshake(p, n, true);
          break;
        case MessageType::welcome:
          decode_handshake(p, n, false);
          break;
        case MessageType::state:
          decode_state(p, n, nodes, scratch.data(), scratch.data() + 96);
          break;
        case MessageType::forces:
          decode_forces(p, n, nodes, scratch.data());
          break;
        default:
          decode_text(p, n, nullptr);
      }
      ++accepted;
    } catch (const FormatError&) {
    }
  }
  EXPECT_LT(accepted, 20000);
}

TEST(Layout, HashSeesEveryIndexAndCheckNamesBadNodes) {
  coupling::InterfaceLayout l;
  l.node_count = 12;
  l.cells = {0, 1, 2, 3, 4, 5, 6, 7, 1, 8, 9, 2, 5, 10, 11, 6};
  const auto h0 = l.hash();
  for (std::size_t i = 0; i < l.cells.size(); ++i) {
    auto m = l;
    m.cells[i] = (m.cells[i] + 1) % 12;
    EXPECT_NE(m.hash(), h0) << i;
  }
  auto m = l;
  m.node_count = 13;
  EXPECT_NE(m.hash(), h0);
  EXPECT_NO_THROW(l.check("structure"));
  m = l;
  m.cells[3] = 12;
  try {
    m.check("structure");
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("node 12"), std::string::npos) << e.what();
  }
  m = l;
  m.cells.pop_back();
  EXPECT_THROW(m.check("structure"), RunError);
}

TEST(ForceWindow, AverageKeepsTheImpulseAndOneStepIsExact) {
  coupling::ForceWindow w(3);
  w.add(0.1, {1.0, 2.0, 3.0});
  EXPECT_EQ(w.mean(), (std::vector<double>{1.0, 2.0, 3.0}));
  const std::vector<double> single = {0.1 * 3, 1.0 / 3, 7e-9};
  w.reset();
  w.add(0.37, single);
  EXPECT_EQ(w.mean(), single);  // bit for bit
  w.add(0.2, {-1.0, 5.0, 0.0});
  w.add(0.05, {2.0, 0.0, 1.0});
  EXPECT_EQ(w.steps(), 3u);
  EXPECT_DOUBLE_EQ(w.dt(), 0.62);
  const auto& m = w.mean();
  const double imp0 = 0.37 * single[0] + 0.2 * -1.0 + 0.05 * 2.0;
  EXPECT_NEAR(m[0] * w.dt(), imp0, 1e-15);
  EXPECT_NEAR(m[1] * w.dt(), 0.37 * single[1] + 1.0, 1e-15);
  w.reset();
  EXPECT_THROW(w.mean(), RunError);
  EXPECT_THROW(w.add(0.0, {1, 2, 3}), RunError);
  EXPECT_THROW(w.add(0.1, {1, 2}), RunError);
}

TEST(Settings, DefaultsOverridesAndBadValues) {
  auto c = CaseFile::parse("end_time = 2.0\n[coupling]\nexchange_every = 3\n", "t.toml");
  auto s = coupling::read_settings(c);
  EXPECT_EQ(s.exchange_every, 3);
  EXPECT_EQ(s.endpoint, "tcp://127.0.0.1:5555");
  EXPECT_EQ(s.end_time, 2.0);
  EXPECT_EQ(s.case_hash, c.hash());
  EXPECT_EQ(coupling::read_settings(c, "ipc:///tmp/x.ipc").endpoint, "ipc:///tmp/x.ipc");
  EXPECT_THROW(coupling::read_settings(c, "http://x"), InputError);
  auto bad = CaseFile::parse("end_time = 1.0\n[coupling]\nendpoint = \"localhost:5\"\n", "b.toml");
  try {
    coupling::read_settings(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.toml:3"), std::string::npos) << e.what();
  }
  auto hb = CaseFile::parse(
      "end_time = 1.0\n[coupling]\nheartbeat_interval = 2.0\npeer_timeout = 3.0\n", "h.toml");
  EXPECT_THROW(coupling::read_settings(hb), InputError);
  auto k = CaseFile::parse("end_time = 1.0\n[coupling]\nexchange_every = 0\n", "k.toml");
  EXPECT_THROW(coupling::read_settings(k), InputError);
}

TEST(Settings, ImplicitSchemeKeysAndTheirRefusals) {
  auto s = coupling::read_settings(CaseFile::parse("end_time = 1.0\n", "i.toml"));
  EXPECT_EQ(s.scheme, coupling::Scheme::staggered);
  auto i = coupling::read_settings(CaseFile::parse(
      "end_time = 1.0\n[coupling]\nscheme = \"implicit\"\nacceleration = \"iqn-ils\"\n"
      "tolerance = 1e-4\nmax_iterations = 30\non_divergence = \"stop\"\n",
      "i.toml"));
  EXPECT_EQ(i.scheme, coupling::Scheme::implicit);
  EXPECT_EQ(i.acceleration, coupling::Acceleration::iqn_ils);
  EXPECT_EQ(i.tolerance, 1e-4);
  EXPECT_EQ(i.max_iterations, 30);
  EXPECT_TRUE(i.stop_on_divergence);
  // Each bad value: exit 2 (InputError), one line naming the file, its line and the key.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"scheme = \"implcit\"", "coupling.scheme"},
      {"scheme = \"implicit\"\ntolerance = 0.0", "coupling.tolerance"},
      {"scheme = \"implicit\"\ntolerance = -1e-3", "coupling.tolerance"},
      {"scheme = \"implicit\"\nmax_iterations = 0", "coupling.max_iterations"},
      {"scheme = \"implicit\"\nacceleration = \"broyden\"", "coupling.acceleration"},
      {"scheme = \"implicit\"\nrelaxation = 1.5", "coupling.relaxation"},
      {"scheme = \"implicit\"\non_divergence = \"ignore\"", "coupling.on_divergence"},
      {"scheme = \"implicit\"\nreuse_windows = -1", "coupling.reuse_windows"},
      {"tolerance = 1e-3", "coupling.tolerance"},  // a key of a scheme that is off
      {"scheme = \"implicit\"\nacceleration = \"aitken\"\nreuse_windows = 4",
       "coupling.reuse_windows"},  // a key of an acceleration that is off
      {"endpoint = \"tcp://127.0.0.1:99999\"", "port 99999"},
      {"endpoint = \"tcp://127.0.0.1:http\"", "port http"},
  };
  for (const auto& [text, key] : bad) {
    try {
      coupling::read_settings(
          CaseFile::parse("end_time = 1.0\n[coupling]\n" + text + "\n", "b.toml"));
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("b.toml:"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Checkpoints are not written by implicit windows yet: refused up front.
  EXPECT_THROW(coupling::read_settings(
                   CaseFile::parse("end_time = 1.0\n[coupling]\nscheme = \"implicit\"\n[output]\n"
                                   "checkpoint_interval = 0.1\n",
                                   "c.toml")),
               InputError);
}

TEST(Settings, DimensionIsTheCasesTopLevelKey) {
  EXPECT_EQ(coupling::read_settings(CaseFile::parse("end_time = 1.0\n", "d.toml")).dimension, 3);
  EXPECT_EQ(coupling::read_settings(CaseFile::parse("dimension = 2\nend_time = 1.0\n", "d.toml"))
                .dimension,
            2);
  for (const char* bad : {"dimension = 1", "dimension = 2.5", "dimension = \"2\""}) {
    try {
      coupling::read_settings(CaseFile::parse(std::string(bad) + "\nend_time = 1.0\n", "d.toml"));
      FAIL() << bad;
    } catch (const InputError& e) {
      // One line naming the file, line and key.
      EXPECT_NE(std::string(e.what()).find("d.toml:1"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("dimension"), std::string::npos) << e.what();
    }
  }
}

TEST(Wire, FirstNonFiniteFindsNaNAndInfinity) {
  std::vector<double> v(100, 1.0);
  EXPECT_EQ(first_non_finite(v.data(), v.size()), 100u);
  v[37] = std::numeric_limits<double>::infinity();
  v[80] = std::nan("");
  EXPECT_EQ(first_non_finite(v.data(), v.size()), 37u);
  EXPECT_EQ(first_non_finite(v.data() + 38, 62), 42u);
  v[37] = -std::numeric_limits<double>::max();  // finite
  EXPECT_EQ(first_non_finite(v.data(), v.size()), 80u);
}

// The fused copy-and-check of the hot path (issue 5): a NaN or infinity at any position, in the
// 8-value blocks and in the tail, is seen; finite extremes are not; the copy is bit for bit.
TEST(Wire, CopyCheckedSeesEveryNonFiniteAndCopiesBitForBit) {
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::signaling_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), -std::nan("")};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1e300, 1e300);
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 16u, 23u, 64u, 1001u}) {
    std::vector<double> a(n), b(n, 0.0);
    for (double& e : a) e = u(rng);
    if (n > 3) {
      a[0] = -0.0;
      a[1] = 4.9e-324;  // the smallest denormal
      a[2] = std::numeric_limits<double>::max();
      a[3] = -std::numeric_limits<double>::max();
    }
    // The dispatcher (the AVX2 loop where the CPU has it) and the portable loop, both.
    auto portable = [](double* d, const double* s, std::size_t m) {
      return detail::copy_checked_loop(reinterpret_cast<unsigned char*>(d),
                                       reinterpret_cast<const unsigned char*>(s), m);
    };
    auto dispatched = [](double* d, const double* s, std::size_t m) {
      return copy_doubles_checked(d, s, m);
    };
    for (int impl = 0; impl < 2; ++impl) {
      auto copy = [&](double* d, const double* s, std::size_t m) {
        return impl ? portable(d, s, m) : dispatched(d, s, m);
      };
      EXPECT_TRUE(copy(b.data(), a.data(), n)) << n;
      EXPECT_EQ(0, std::memcmp(a.data(), b.data(), 8 * n)) << n;
      for (std::size_t i = 0; i < n; ++i)
        for (double s : specials) {
          std::vector<double> c = a;
          c[i] = s;
          std::fill(b.begin(), b.end(), 0.0);
          ASSERT_FALSE(copy(b.data(), c.data(), n)) << "impl " << impl << " n " << n << " at " << i;
          EXPECT_EQ(0, std::memcmp(c.data(), b.data(), 8 * n));  // copied all the same
          EXPECT_EQ(first_non_finite(b.data(), n), i);
        }
    }
  }
}

// The all_finite flag of the four array codecs: set in the same call that copies, for x and v
// separately, and the arrays still round-trip bit for bit.
TEST(Wire, CodecsReportNonFiniteValuesWhileCopying) {
  const std::uint32_t n = 37;
  std::vector<double> x(3 * n, 1.5), v(3 * n, -2.5), f(3 * n, 3.0);
  Header h;
  h.type = static_cast<std::uint16_t>(MessageType::state);
  std::vector<unsigned char> m(state_message_bytes(n)), fm(forces_message_bytes(n));
  std::vector<double> x2(3 * n), v2(3 * n), f2(3 * n);
  bool finite = false;
  encode_state(m.data(), h, x.data(), v.data(), n, &finite);
  EXPECT_TRUE(finite);
  decode_state(m.data() + kHeaderBytes, m.size() - kHeaderBytes, n, x2.data(), v2.data(), &finite);
  EXPECT_TRUE(finite);
  encode_forces(fm.data(), h, f.data(), n, 2, &finite);
  EXPECT_TRUE(finite);
  EXPECT_EQ(
      decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), &finite), 2u);
  EXPECT_TRUE(finite);

  for (int which = 0; which < 2; ++which) {
    std::vector<double> xb = x, vb = v;
    (which ? vb : xb)[3 * n - 1] = std::numeric_limits<double>::infinity();  // the last value
    encode_state(m.data(), h, xb.data(), vb.data(), n, &finite);
    EXPECT_FALSE(finite) << which;
    finite = true;
    decode_state(m.data() + kHeaderBytes, m.size() - kHeaderBytes, n, x2.data(), v2.data(),
                 &finite);
    EXPECT_FALSE(finite) << which;
    EXPECT_EQ(0, std::memcmp(xb.data(), x2.data(), 8 * xb.size()));
    EXPECT_EQ(0, std::memcmp(vb.data(), v2.data(), 8 * vb.size()));
  }
  f[40] = std::nan("");
  encode_forces(fm.data(), h, f.data(), n, 2, &finite);
  EXPECT_FALSE(finite);
  finite = true;
  decode_forces(fm.data() + kHeaderBytes, fm.size() - kHeaderBytes, n, f2.data(), &finite);
  EXPECT_FALSE(finite);
  EXPECT_EQ(first_non_finite(f2.data(), f2.size()), 40u);
}
