// Observed order and Richardson extrapolation (see richardson.hpp).
#include "aqueous/fem/richardson.hpp"

#include "aqueous/common/error.hpp"

#include <cmath>

namespace aqueous::fem {

RichardsonResult richardson_from_counts(double n3, double phi3, double n2, double phi2, double n1, double phi1,
                                        int dimension) {
  if (!(n3 > 0 && n3 < n2 && n2 < n1))
    throw InputError("Richardson extrapolation needs strictly increasing element counts (got " + std::to_string(n3) +
                     ", " + std::to_string(n2) + ", " + std::to_string(n1) + ")");
  const double r21 = std::pow(n1 / n2, 1.0 / dimension), r32 = std::pow(n2 / n3, 1.0 / dimension);
  const double e21 = phi2 - phi1, e32 = phi3 - phi2;
  RichardsonResult res;
  if (e21 == 0.0 || e32 == 0.0) {
    res.note = "no change between two levels";
    return res;
  }
  const double s = (e32 / e21) > 0 ? 1.0 : -1.0;
  if (s < 0) {
    res.note = "oscillatory convergence (the differences change sign)";
    return res;
  }
  const double ln_ratio = std::log(std::abs(e32 / e21));
  double p = std::abs(ln_ratio) / std::log(r21);  // uniform-ratio start
  res.converged_iteration = false;
  for (int it = 0; it < 200; ++it) {
    const double num = std::pow(r21, p) - s, den = std::pow(r32, p) - s;
    const double q = (num > 0 && den > 0) ? std::log(num / den) : 0.0;
    const double p_new = std::abs(ln_ratio + q) / std::log(r21);
    if (std::abs(p_new - p) < 1e-12 * std::max(1.0, p)) {
      p = p_new;
      res.converged_iteration = true;
      break;
    }
    p = p_new;
  }
  res.monotone = true;
  res.observed_order = p;
  const double rp = std::pow(r21, p);
  res.extrapolated = (rp * phi1 - phi2) / (rp - 1.0);
  res.gci_fine = 1.25 * std::abs((phi1 - phi2) / phi1) / (rp - 1.0);
  return res;
}

}  // namespace aqueous::fem
