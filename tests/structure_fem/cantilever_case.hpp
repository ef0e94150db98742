// The cantilever obstacle of the verification (0.012 x 0.146 x 0.080 m, E = 1 MPa,
// nu = 0, rho = 2500 kg/m^3, base z- clamped) as case-file text, with the knobs the tests turn.
#pragma once

#include <sstream>
#include <string>

#include "structure_fem/beam_theory.hpp"

namespace fem_test {

constexpr double kS = 0.012, kB = 0.146, kH = 0.080, kE = 1.0e6, kRho = 2500.0;

inline fsi::fem::CantileverBeam beam() { return {kH, kS, kB, kE, 0.0, kRho}; }

struct CaseOptions {
  int order = 2;
  int nx = 2, ny = 1, nz = 8;
  std::string material = "saint_venant_kirchhoff";
  std::string analysis = "dynamic";
  double end_time = 0.5;
  double gravity_z = 0.0;
  double tip_force = 0.0;  // [[structure.load]] on z+, along x (dead)
  double preload = 0.0;    // [structure.preload] on z+, along x, released at t = 0
  int load_steps = 10;
  double rayleigh_alpha = 0.0;
  std::string wetted = "[\"x-\", \"x+\", \"y-\", \"y+\", \"z+\"]";
  double interface_depth = 0.0;
  std::string extra;  // appended to [structure]
};

inline std::string cantilever_case(const CaseOptions& o) {
  std::ostringstream s;
  s << "end_time = " << o.end_time << "\n"
    << "gravity = [0.0, 0.0, " << o.gravity_z << "]\n"
    << "[structure]\n"
    << "element_order = " << o.order << "\n"
    << "material = \"" << o.material << "\"\n"
    << "analysis = \"" << o.analysis << "\"\n"
    << "youngs_modulus = " << kE << "\npoisson_ratio = 0.0\ndensity = " << kRho << "\n"
    << "fixed = [\"z-\"]\n"
    << "wetted = " << o.wetted << "\n"
    << "interface_depth = " << o.interface_depth << "\n"
    << "load_steps = " << o.load_steps << "\n"
    << "rayleigh_alpha = " << o.rayleigh_alpha << "\n"
    << o.extra << "\n"
    << "[structure.geometry]\ntype = \"box\"\nsize = [" << kS << ", " << kB << ", " << kH << "]\n"
    << "cells = [" << o.nx << ", " << o.ny << ", " << o.nz << "]\n";
  if (o.tip_force != 0)
    s << "[[structure.load]]\nfaces = [\"z+\"]\nforce = [" << o.tip_force << ", 0.0, 0.0]\n";
  if (o.preload != 0)
    s << "[structure.preload]\nfaces = [\"z+\"]\nforce = [" << o.preload << ", 0.0, 0.0]\n";
  s << "[[structure.watch]]\nname = \"tip\"\npoint = [" << kS / 2 << ", " << kB / 2 << ", " << kH
    << "]\n";
  return s.str();
}

}  // namespace fem_test
