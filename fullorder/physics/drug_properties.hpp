#pragma once
// Diffusivity of the dissolved drug (paper §2.2, "Drug Transport").
//
//   Stokes-Einstein     D = k_B T / (6 pi mu r)
//   molecular radius    r = (3 v M_w / (4 pi N_A))^(1/3)       (sphere of the molecule's volume)
//
// The paper's radius formula is lost from its text. We use the volume of a
// sphere of partial specific volume v = 0.73 cm^3/g, which is Erickson's
// empirical relation R_min = 0.066 M^(1/3) nm (M in Da): H. P. Erickson (2009),
// "Size and shape of protein molecules at the nanometer level determined by
// sedimentation, gel filtration, and electron microscopy", Biol. Proced. Online
// 11:32-51, eq. (1). For bimatoprost (M_w = 415.6 g/mol) at T = 34.51 C and
// mu = 0.7269 mPa s: r = 0.494 nm, D = 6.28e-10 m^2/s.
// For comparison only, the empirical correlation of Young, Carroad & Bell
// (1980), Biotechnol. Bioeng. 22:947, D = 8.34e-8 T / (mu M^(1/3)) cm^2/s
// (T in K, mu in cP), gives 4.73e-10 m^2/s for the same molecule.
// Any D can be set directly by the caller instead (the transport operator
// takes D as a number).
namespace aqueous::physics {

inline constexpr double kBoltzmann_J_K = 1.380649e-23;    ///< exact (SI 2019), the paper's k_b
inline constexpr double kAvogadro_1_mol = 6.02214076e23;  ///< exact (SI 2019)

struct DrugParams {
  double molecular_weight_g_mol = 0.0;               ///< M_w > 0 (bimatoprost 415.6)
  double temperature_K = 0.0;                        ///< T > 0 (paper: 34.51 C)
  double viscosity_Pa_s = 0.0;                       ///< mu > 0 (paper: 0.7269 mPa s)
  double partial_specific_volume_cm3_g = 0.73;       ///< v > 0 of the radius relation (Erickson 2009)
};

struct DrugDiffusivity {
  double radius_m = 0.0;              ///< r of the radius relation
  double diffusivity_m2_s = 0.0;      ///< Stokes-Einstein D (the value used)
  double young_1980_m2_s = 0.0;       ///< Young-Carroad-Bell correlation, for comparison
};

/// Radius of a sphere with the molecule's volume v M_w / N_A [m].
/// @throws InputError naming the quantity if M_w or v is not positive
double molecular_radius_m(double molecular_weight_g_mol, double partial_specific_volume_cm3_g = 0.73);

/// Stokes-Einstein D = k_B T / (6 pi mu r) [m^2/s].
/// @throws InputError naming the quantity if T, mu or r is not positive
double stokes_einstein_m2_s(double temperature_K, double viscosity_Pa_s, double radius_m);

/// Young, Carroad & Bell (1980): D = 8.34e-8 T / (mu_cP M_w^(1/3)) cm^2/s, returned in m^2/s.
double young_carroad_bell_m2_s(double temperature_K, double viscosity_Pa_s, double molecular_weight_g_mol);

/// r and D of the drug (see the file comment).
/// @throws InputError naming the first non-positive parameter
DrugDiffusivity drug_diffusivity(const DrugParams& params);

}  // namespace aqueous::physics
