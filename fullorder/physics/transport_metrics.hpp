#pragma once
// Outputs of a transport run (paper Figures 4-5), all linear
// in the concentration, y = w . c, so that the reduced models evaluate them
// with w^T Phi:
//
//   retention       int_fluid c_h dx / dose                      (Figure 5)
//   AC mean         int_AC c_h dx / |AC|
//   quadrant means  cbar_k = int_{AC_k} c_h dx / |AC_k|, k = 1..4, the AC split by the
//                   planes x' = 0 and y' = 0 through the optical axis (x', y' = x, y rotated
//                   by quadrant_rotation about z): 1 superior-nasal (x' > 0, y' > 0),
//                   2 superior-temporal (x' > 0, y' < 0), 3 inferior-temporal, 4 inferior-nasal
//   CV              sigma / mean of the four cbar_k, population sigma (Figure 4)
//
// The quadrant indicators cut through cells; w_k and |AC_k| use the same cell
// quadrature (degree 8), so a uniform c gives cbar_k = c exactly and CV = 0.
#include "aqueous/physics/transport.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace aqueous::physics {

struct OutputFunctionals {
  Eigen::VectorXd fluid;                  ///< int_fluid c_h = fluid . c
  Eigen::VectorXd ac;                     ///< int_AC c_h
  std::array<Eigen::VectorXd, 4> quadrant;  ///< int_{AC_k} c_h
  double fluid_volume_m3 = 0.0;
  double ac_volume_m3 = 0.0;
  std::array<double, 4> quadrant_volume_m3{};
};

/// @param[in] ac_region_tags          cells of the anterior chamber
/// @param[in] quadrant_rotation_rad   rotation of the split planes about the optical axis (z)
/// @throws InputError if a quadrant has no volume (no AC cells or a degenerate split)
OutputFunctionals output_functionals(const TransportOperator& op, const std::vector<int>& ac_region_tags,
                                     double quadrant_rotation_rad = 0.0);

/// Scalar outputs of one state.
struct TransportOutputs {
  double in_fluid = 0.0;                  ///< int_fluid c_h
  double ac_mean = 0.0;                   ///< int_AC c_h / |AC|
  std::array<double, 4> quadrant_mean{};  ///< cbar_k
  double cv = 0.0;                        ///< sigma / mean of cbar_k (0 if the mean is 0)
};

TransportOutputs evaluate_outputs(const OutputFunctionals& w, const Eigen::VectorXd& c);

/// Population CV of four quadrant means (0 when their mean is not positive).
double quadrant_cv(const std::array<double, 4>& means);

}  // namespace aqueous::physics
