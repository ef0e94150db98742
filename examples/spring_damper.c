/* spring_damper.c: the same box on a spring and damper as spring_damper.cc, through the C API
 * (fsi_coupling.h) alone: what a C, Fortran (iso_c_binding) or other FFI program does.
 *   m z'' = F_z(fluid) - k z - c z' + m g_z        (z: displacement from the rest length) */
#include <fsi_coupling.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char* kHelp =
    "usage: spring_damper_c CASE.toml [--out DIR] [--set key=value ...] [--endpoint URL]\n"
    "A box on a vertical spring and damper. [structure] keys: mass (kg), stiffness (N/m),\n"
    "damping (N s/m), center and size ([x, y, z], m). Writes DIR/timeseries.csv (t, z, vz, Fz).\n";

/* One line on stderr and the project's exit code: 2 bad input, 1 a run-time failure. */
static int stop(fsi_structure* s, int rc) {
  fprintf(stderr, "spring_damper_c: error: %s\n", fsi_last_error());
  fsi_structure_fail(s, fsi_last_error());
  fsi_structure_close(s);
  return -rc;
}

int main(int argc, char** argv) {
  const double pi = 3.14159265358979323846, zero = 0.0, down[3] = {0.0, 0.0, -9.8};
  const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const uint32_t cells[8] = {0, 1, 2, 3, 4, 5, 6, 7}; /* one hexahedron, VTK order */
  fsi_structure* s = NULL;
  double m, k, c, center[3], size[3], g[3], x0[24], x[24], v[24] = {0}, f[24];
  double z = 0, w = 0, dt = 0, own_dt;
  char path[4096], scheme[32], row[128] = "";
  double z_start = 0, w_start = 0;
  FILE* ts;
  int i, d, rc;
  for (i = 1; i < argc; ++i)
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return fputs(kHelp, stdout), 0;

  if ((rc = fsi_structure_open(argc, argv, "spring_damper_c", 0.0, &s)) != FSI_OK ||
      (rc = fsi_case_double(s, "structure.mass", NULL, &m)) != FSI_OK ||
      (rc = fsi_case_double(s, "structure.stiffness", NULL, &k)) != FSI_OK ||
      (rc = fsi_case_double(s, "structure.damping", &zero, &c)) != FSI_OK ||
      (rc = fsi_case_vector(s, "structure.center", 3, NULL, center)) != FSI_OK ||
      (rc = fsi_case_vector(s, "structure.size", 3, NULL, size)) != FSI_OK ||
      (rc = fsi_case_vector(s, "gravity", 3, down, g)) != FSI_OK)
    return stop(s, rc);
  for (i = 0; i < 8; ++i)
    for (d = 0; d < 3; ++d)
      x[3 * i + d] = x0[3 * i + d] = center[d] + (corner[i][d] - 0.5) * size[d];
  own_dt = 2 * pi * sqrt(m / k) / 200; /* 1/200 of the period; longer windows are subcycled */
  /* coupling.scheme = "implicit" (light structures): the fluid may repeat a window, and this
   * solver goes back to the state it kept at the window's start (PROTOCOL.md "Implicit
   * windows"). */
  if ((rc = fsi_case_string(s, "coupling.scheme", "staggered", scheme, sizeof scheme)) != FSI_OK ||
      (rc = fsi_structure_set_can_repeat(s, !strcmp(scheme, "implicit"))) != FSI_OK ||
      (rc = fsi_structure_handshake(s, 8, cells, 1)) != FSI_OK)
    return stop(s, rc);

  snprintf(path, sizeof path, "%s/timeseries.csv", fsi_structure_out_dir(s));
  if (!(ts = fopen(path, "w"))) {
    fprintf(stderr, "spring_damper_c: error: cannot write %s\n", path);
    fsi_structure_fail(s, "cannot write timeseries.csv");
    fsi_structure_close(s);
    return 1;
  }
  fprintf(ts, "t,z,vz,Fz\n%.17g,%.17g,%.17g,%.17g\n", 0.0, z, w, 0.0);
  while ((rc = fsi_structure_exchange(s, x, v, f, &dt)) == FSI_OK) {
    if (fsi_structure_window_repeated(s)) { /* implicit: the same window again, from its start */
      z = z_start, w = w_start;
    } else { /* a new window: the state just sent is final */
      fputs(row, ts);
      row[0] = '\0';
      z_start = z, w_start = w;
    }
    const int n = (int)ceil(dt / own_dt - 1e-9);
    const double h = dt / n;
    double fz = 0;
    for (i = 2; i < 24; i += 3) fz += f[i];
    for (i = 0; i < n; ++i) { /* velocity Verlet, as spring_damper.cc */
      const double a0 = (fz - k * z - c * w) / m + g[2];
      z += h * w + 0.5 * h * h * a0;
      w += 0.5 * h * (a0 + (fz - k * z - c * (w + h * a0)) / m + g[2]);
    }
    for (i = 0; i < 8; ++i) x[3 * i + 2] = x0[3 * i + 2] + z, v[3 * i + 2] = w;
    snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g\n", fsi_structure_time(s), z, w, fz);
  }
  fputs(row, ts);
  fclose(ts);
  if (rc != FSI_FINISHED || (rc = fsi_structure_goodbye(s)) != FSI_OK) return stop(s, rc);
  fsi_structure_close(s);
  return 0;
}
