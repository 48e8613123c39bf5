// Linear output functionals of transport runs (see transport_metrics.hpp).
#include "aqueous/physics/transport_metrics.hpp"

#include "aqueous/common/error.hpp"

#include <cmath>
#include <string>

namespace aqueous::physics {

OutputFunctionals output_functionals(const TransportOperator& op, const std::vector<int>& ac_region_tags,
                                     double quadrant_rotation_rad) {
  constexpr int kDegree = 8;  // the quadrant indicators cut cells: a rich rule, the same for w and |AC_k|
  const double cr = std::cos(quadrant_rotation_rad), sr = std::sin(quadrant_rotation_rad);
  OutputFunctionals w;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(op.n_dofs());
  w.fluid = op.mass() * ones;
  w.fluid_volume_m3 = w.fluid.sum();
  w.ac = op.galerkin_load([](const Eigen::Vector3d&) { return 1.0; }, ac_region_tags, kDegree);
  w.ac_volume_m3 = w.ac.sum();
  for (int k = 0; k < 4; ++k) {
    const bool superior = k < 2, nasal = (k == 0 || k == 3);
    w.quadrant[k] = op.galerkin_load(
        [=](const Eigen::Vector3d& x) {
          const double xr = cr * x.x() + sr * x.y(), yr = -sr * x.x() + cr * x.y();
          return ((xr > 0) == superior && (yr > 0) == nasal) ? 1.0 : 0.0;
        },
        ac_region_tags, kDegree);
    w.quadrant_volume_m3[k] = w.quadrant[k].sum();
    if (!(w.quadrant_volume_m3[k] > 0.0))
      throw InputError("transport: anterior-chamber quadrant " + std::to_string(k + 1) + " has no volume");
  }
  return w;
}

double quadrant_cv(const std::array<double, 4>& means) {
  double mean = 0.0;
  for (double m : means) mean += m / 4.0;
  if (!(mean > 0.0)) return 0.0;
  double var = 0.0;
  for (double m : means) var += (m - mean) * (m - mean) / 4.0;
  return std::sqrt(var) / mean;
}

TransportOutputs evaluate_outputs(const OutputFunctionals& w, const Eigen::VectorXd& c) {
  TransportOutputs o;
  o.in_fluid = w.fluid.dot(c);
  o.ac_mean = w.ac.dot(c) / w.ac_volume_m3;
  for (int k = 0; k < 4; ++k) o.quadrant_mean[k] = w.quadrant[k].dot(c) / w.quadrant_volume_m3[k];
  o.cv = quadrant_cv(o.quadrant_mean);
  return o;
}

}  // namespace aqueous::physics
