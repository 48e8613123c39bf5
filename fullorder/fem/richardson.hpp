#pragma once
// Observed order and Richardson extrapolation from three mesh levels with
// non-uniform refinement ratios: the procedure of Celik et al. (2008), "Procedure
// for estimation and reporting of uncertainty due to discretization in CFD
// applications", J. Fluids Eng. 130:078001 (the ASME V&V 20 grid convergence index).
//
// Levels 1 (finest), 2, 3 (coarsest) with representative sizes h1 < h2 < h3
// (for unstructured 3-D meshes h = (V / N_cells)^(1/3), so r = (N_fine / N_coarse)^(1/3)),
// values phi_1..3:
//   r21 = h2/h1, r32 = h3/h2, e21 = phi2 - phi1, e32 = phi3 - phi2, s = sign(e32/e21)
//   p = |ln|e32/e21| + q(p)| / ln r21,  q(p) = ln((r21^p - s) / (r32^p - s))   (fixed point)
//   phi_ext = (r21^p phi1 - phi2) / (r21^p - 1)
//   GCI_fine = 1.25 |(phi1 - phi2)/phi1| / (r21^p - 1)
// Meaningful only for monotone convergence (s > 0); oscillatory (s < 0) or
// stagnant (e21 = 0 or e32 = 0) data are reported as such, not extrapolated.
#include <string>

namespace aqueous::fem {

struct RichardsonResult {
  bool monotone = false;           ///< s > 0 and both differences non-zero: p and phi_ext are set
  bool converged_iteration = false;///< the fixed point for p converged
  double observed_order = 0.0;     ///< p (in powers of h)
  double extrapolated = 0.0;       ///< phi_ext
  double gci_fine = 0.0;           ///< relative uncertainty of phi1 [-]
  std::string note;                ///< why no extrapolation (empty when monotone)
};

/// @param[in] n_cells_3, n_cells_2, n_cells_1  element counts, coarsest first (n3 < n2 < n1)
/// @param[in] phi_3, phi_2, phi_1              the quantity on those meshes
/// @param[in] dimension                        3 (h ~ N^(-1/3)) or 2 or 1
/// @throws InputError if the counts do not increase strictly
RichardsonResult richardson_from_counts(double n_cells_3, double phi_3, double n_cells_2, double phi_2,
                                        double n_cells_1, double phi_1, int dimension = 3);

}  // namespace aqueous::fem
