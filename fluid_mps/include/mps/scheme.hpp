// The fluid scheme's named choices ([fluid] keys, fluid_mps/README.md "Schemes"): the preset
// fluid.scheme = "seed" (Eq. 1-43 as printed) or "enhanced", and the operators it assembles.
#pragma once

#include "fsi/case_file.hpp"
#include "mps/solver.hpp"

namespace mps {

/// Reads fluid.scheme, fluid.density_model, fluid.density_diffusion, fluid.diffusion_delta,
/// fluid.shifting, fluid.shifting_coefficient and fluid.shifting_max into prm. A preset only
/// changes the defaults: a key given in the case file (or by --set) wins. Call after the other
/// fluid keys (it may also set the pressure gradient's default, fluid.pressure_gradient).
/// Throws fsi::InputError naming the key, the value and the choices.
void read_fluid_scheme(const fsi::CaseFile& cf, SolverParams& prm);

/// The scheme's name for summaries: "seed", "enhanced" or "custom".
std::string scheme_name(const SolverParams& prm);

}  // namespace mps
