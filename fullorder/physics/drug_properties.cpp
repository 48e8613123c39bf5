// Stokes-Einstein diffusivity with a volume-based molecular radius (see drug_properties.hpp).
#include "aqueous/physics/drug_properties.hpp"

#include "aqueous/common/error.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace aqueous::physics {
namespace {

void require_positive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw InputError(std::string(what) + " must be a positive number, got " + std::to_string(value));
}

}  // namespace

double molecular_radius_m(double molecular_weight_g_mol, double partial_specific_volume_cm3_g) {
  require_positive(molecular_weight_g_mol, "drug.molecular_weight_g_mol");
  require_positive(partial_specific_volume_cm3_g, "drug partial specific volume (cm^3/g)");
  const double volume_m3 = partial_specific_volume_cm3_g * 1e-6 * molecular_weight_g_mol / kAvogadro_1_mol;
  return std::cbrt(3.0 * volume_m3 / (4.0 * std::numbers::pi));
}

double stokes_einstein_m2_s(double temperature_K, double viscosity_Pa_s, double radius_m) {
  require_positive(temperature_K, "drug temperature (K)");
  require_positive(viscosity_Pa_s, "drug viscosity (Pa s)");
  require_positive(radius_m, "molecular radius (m)");
  return kBoltzmann_J_K * temperature_K / (6.0 * std::numbers::pi * viscosity_Pa_s * radius_m);
}

double young_carroad_bell_m2_s(double temperature_K, double viscosity_Pa_s, double molecular_weight_g_mol) {
  require_positive(temperature_K, "drug temperature (K)");
  require_positive(viscosity_Pa_s, "drug viscosity (Pa s)");
  require_positive(molecular_weight_g_mol, "drug.molecular_weight_g_mol");
  const double mu_cP = viscosity_Pa_s * 1e3;
  return 8.34e-8 * temperature_K / (mu_cP * std::cbrt(molecular_weight_g_mol)) * 1e-4;
}

DrugDiffusivity drug_diffusivity(const DrugParams& params) {
  DrugDiffusivity d;
  d.radius_m = molecular_radius_m(params.molecular_weight_g_mol, params.partial_specific_volume_cm3_g);
  d.diffusivity_m2_s = stokes_einstein_m2_s(params.temperature_K, params.viscosity_Pa_s, d.radius_m);
  d.young_1980_m2_s = young_carroad_bell_m2_s(params.temperature_K, params.viscosity_Pa_s,
                                              params.molecular_weight_g_mol);
  return d;
}

}  // namespace aqueous::physics
