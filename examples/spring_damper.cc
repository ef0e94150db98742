// spring_damper.cc: a rigid box on a vertical spring and damper, coupled to a fluid through the
// installed coupling package's C++ API (find_package(fsi_coupling), fsi/coupling/*.hpp). The
// whole of a structure solver: read the case, declare the interface (one hexahedron, the box),
// then each window send positions and velocities, receive forces, advance exactly dt.
//   m z'' = F_z(fluid) - k z - c z' + m g_z        (z: displacement from the rest length)
#include <fsi/case_file.hpp>
#include <fsi/cli.hpp>
#include <fsi/coupling/settings.hpp>
#include <fsi/coupling/structure_endpoint.hpp>
#include <fsi/error.hpp>
#include <fsi/output.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

const char* kHelp =
    R"(usage: spring_damper_cpp CASE.toml [--out DIR] [--set key=value ...] [--endpoint URL]
A box on a vertical spring and damper. [structure] keys: mass (kg), stiffness (N/m), damping
(N s/m), center and size ([x, y, z], m). Writes DIR/timeseries.csv (t, z, vz, Fz).
)";

int body(int argc, char** argv) {
  const fsi::CommandLine cl = fsi::parse_command_line(argc, argv, {"--endpoint"});
  if (cl.help) return std::fputs(kHelp, stdout), 0;
  const fsi::CaseFile c = fsi::CaseFile::load(cl.case_path, cl.overrides);
  const double m = c.get_positive("structure.mass"), k = c.get_positive("structure.stiffness");
  const double damping = c.get_double("structure.damping", 0.0);
  const auto center = c.get_vector("structure.center", 3), size = c.get_vector("structure.size", 3);
  const double g = c.get_vector("gravity", 3, {0.0, 0.0, -9.8})[2];
  const auto settings = fsi::coupling::read_settings(
      c, cl.opts.count("--endpoint") ? cl.opts.at("--endpoint") : std::string());
  c.mark_used("fluid"), c.mark_used("structure.solver"), c.mark_used("output");
  c.check_all_used();  // a mistyped key is an error, as in every solver of the project

  // The interface: the box's 8 corners, one hexahedron in VTK order.
  fsi::coupling::InterfaceLayout layout{8, {0, 1, 2, 3, 4, 5, 6, 7}};
  std::vector<double> x0;
  const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& o : corner)
    for (int d = 0; d < 3; ++d) x0.push_back(center[d] + (o[d] - 0.5) * size[d]);

  fsi::make_output_dir(cl.out_dir);
  // The integrator's step: 1/200 of the period; a longer window is subcycled.
  const double own_dt = 2 * M_PI * std::sqrt(m / k) / 200;
  fsi::coupling::StructureEndpoint ep(settings, "spring_damper_cpp", own_dt);
  ep.handshake(layout);
  fsi::CsvWriter ts(cl.out_dir + "/timeseries.csv", {"t", "z", "vz", "Fz"});
  std::vector<double> x = x0, v(24, 0.0), f;
  double z = 0, w = 0, dt = 0;
  ts.row({0, z, w, 0});
  try {
    for (;;) {
      ep.send_state(x, v);
      if (!ep.receive_forces(f, dt)) break;  // the fluid ended the run
      double fz = 0;
      for (int i = 2; i < 24; i += 3) fz += f[i];
      // Velocity Verlet over n equal substeps (exact dt: the fluid's clock).
      const int n = static_cast<int>(std::ceil(dt / own_dt - 1e-9));
      const double h = dt / n;
      auto acc = [&](double zz, double ww) { return (fz - k * zz - damping * ww) / m + g; };
      for (int s = 0; s < n; ++s) {
        const double a0 = acc(z, w);
        z += h * w + 0.5 * h * h * a0;
        w += 0.5 * h * (a0 + acc(z, w + h * a0));
      }
      for (int i = 0; i < 8; ++i) x[3 * i + 2] = x0[3 * i + 2] + z, v[3 * i + 2] = w;
      ts.row({ep.time(), z, w, fz});
    }
    ep.goodbye();
  } catch (const std::exception& e) {
    ep.fail(e.what());  // the fluid learns why at once
    throw;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fsi::run_main("spring_damper_cpp", body, argc, argv); }
