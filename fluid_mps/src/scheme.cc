#include "mps/scheme.hpp"

#include <string>

namespace mps {

namespace {
// A choice key: its value must be one of `choices` (the message lists them).
std::string choice(const fsi::CaseFile& cf, const std::string& key, const std::string& fallback,
                   std::initializer_list<const char*> choices) {
  const std::string v = cf.get_string(key, fallback);
  std::string list;
  bool ok = false;
  for (const char* c : choices) {
    ok = ok || v == c;
    list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
  }
  cf.require(ok, key, "unknown choice \"" + v + "\" (choose " + list + ")");
  return v;
}
}  // namespace

bool continuity_density(const SolverParams& prm) {
  return prm.density_model == SolverParams::DensityModel::Continuity;
}

// The enhanced preset's shifting floor U_s / c (read_fluid_scheme, scheme_name).
constexpr double kEnhancedShiftingFloor = 0.025;

void read_fluid_scheme(const fsi::CaseFile& cf, SolverParams& prm) {
  // The enhanced preset: continuity density with hydrostatic-free diffusion (delta = 0.1),
  // shifting down the gradient's zero-order error (also at rest) and the corrected gradient; see
  // fluid_mps/README.md for what each buys on every scene.
  const std::string scheme = choice(cf, "fluid.scheme", "seed", {"seed", "enhanced"});
  const bool enh = scheme == "enhanced";
  const std::string dm = choice(cf, "fluid.density_model", enh ? "continuity" : "summation",
                                {"summation", "continuity"});
  prm.density_model = dm == "continuity" ? SolverParams::DensityModel::Continuity
                                         : SolverParams::DensityModel::Summation;
  const std::string dd = choice(cf, "fluid.density_diffusion", enh ? "fourtakas" : "none",
                                {"none", "molteni", "fourtakas", "antuono"});
  prm.density_diffusion = dd == "fourtakas" ? SolverParams::DensityDiffusion::Fourtakas
                          : dd == "molteni" ? SolverParams::DensityDiffusion::Molteni
                          : dd == "antuono" ? SolverParams::DensityDiffusion::Antuono
                                            : SolverParams::DensityDiffusion::None;
  cf.require(dd == "none" || dm == "continuity", "fluid.density_diffusion",
             "\"" + dd + "\" diffuses the continuity density: needs fluid.density_model = " +
                 "\"continuity\"");
  prm.diffusion_delta = cf.get_double("fluid.diffusion_delta", 0.1);
  cf.require(prm.diffusion_delta >= 0.0 && prm.diffusion_delta <= 1.0, "fluid.diffusion_delta",
             "must lie in [0, 1] (delta-SPH uses 0.1)");
  const std::string sh =
      choice(cf, "fluid.shifting", enh ? "consistency" : "none", {"none", "lind", "consistency"});
  prm.shifting = sh == "lind"          ? SolverParams::Shifting::Lind
                 : sh == "consistency" ? SolverParams::Shifting::Consistency
                                       : SolverParams::Shifting::None;
  prm.shifting_coefficient = cf.get_double("fluid.shifting_coefficient", 2.0);
  cf.require(prm.shifting_coefficient > 0.0 && prm.shifting_coefficient <= 20.0,
             "fluid.shifting_coefficient", "must lie in (0, 20] (Skillen et al. 2013: 1-6)");
  prm.shifting_max = cf.get_double("fluid.shifting_max", 0.1);
  cf.require(prm.shifting_max > 0.0 && prm.shifting_max <= 0.5, "fluid.shifting_max",
             "must lie in (0, 0.5]: a fraction of the particle spacing per step");
  // The consistency vector needs the still water shifted too (particle_shifting.cc); 0.025 c
  // is 0.5 m/s at c = 20 m/s, the value measured on the still-water tank (fluid_mps/README.md).
  prm.shifting_floor =
      cf.get_double("fluid.shifting_floor", sh == "consistency" ? kEnhancedShiftingFloor : 0.0);
  cf.require(prm.shifting_floor >= 0.0 && prm.shifting_floor <= 0.2, "fluid.shifting_floor",
             "must lie in [0, 0.2] (a fraction of the sound speed)");
  const std::string wt =
      choice(cf, "fluid.wall_terms", enh ? "normal" : "full", {"full", "normal"});
  prm.wall_normal_terms = wt == "normal";
  if (enh && !cf.has("fluid.pressure_gradient")) {
    prm.gradient_correction = true;
    prm.gradient_min_shift = false;
  }
  // The corrected gradient's form for particles that see a finer level (SolverParams::
  // cross_level_difference). The enhanced preset takes "difference" in 2D, where the symmetric
  // form leaves the finer side 5-8 % of rho g H low (cases/hydrostatic_2d/box_interface.toml),
  // and keeps "symmetric" in 3D, where the box tank showed no step with it and sat 0.3-1 % higher
  // with "difference" (cases/hydrostatic/box_interface.toml; fluid_mps/README.md, "The level
  // interface"). The seed's summation density needs the symmetric form's repulsion: with
  // "difference" the 2D water entry (seed scheme, corrected gradient) put a particle through the
  // floor at an interface at 0.51 s, hence the refusal below.
  const bool enhanced_default =
      enh && prm.gradient_correction && continuity_density(prm) && prm.dimension.plane();
  const std::string xl =
      choice(cf, "fluid.cross_level_gradient", enhanced_default ? "difference" : "symmetric",
             {"symmetric", "difference"});
  prm.cross_level_difference = xl == "difference";
  cf.require(!prm.cross_level_difference || prm.gradient_correction, "fluid.cross_level_gradient",
             "\"difference\" is a form of the corrected gradient: needs fluid.pressure_gradient = "
             "\"corrected\"");
  cf.require(!prm.cross_level_difference || continuity_density(prm), "fluid.cross_level_gradient",
             "\"difference\" needs fluid.density_model = \"continuity\" (with the summation "
             "density a particle at an interface went through the floor)");
}

std::string scheme_name(const SolverParams& prm) {
  using S = SolverParams;
  const bool seed = prm.density_model == S::DensityModel::Summation &&
                    prm.density_diffusion == S::DensityDiffusion::None &&
                    prm.shifting == S::Shifting::None && !prm.gradient_correction &&
                    !prm.wall_normal_terms && !prm.cross_level_difference;
  const bool enhanced = prm.density_model == S::DensityModel::Continuity &&
                        prm.density_diffusion == S::DensityDiffusion::Fourtakas &&
                        prm.shifting == S::Shifting::Consistency &&
                        prm.shifting_floor == kEnhancedShiftingFloor && prm.gradient_correction &&
                        prm.wall_normal_terms &&
                        prm.cross_level_difference == prm.dimension.plane();
  return seed ? "seed" : enhanced ? "enhanced" : "custom";
}

}  // namespace mps
