// Affine flow basis: four Stokes solves with one factorisation, and their combination (flow_basis.hpp).
#include "aqueous/physics/flow_basis.hpp"

#include "aqueous/common/error.hpp"

#include <string>

namespace aqueous::physics {

FlowSolution FlowBasis::combine(double inflow_m3_s, const Eigen::Vector3d& gravity_m_s2, double buoyancy_scale,
                                double outlet_pressure_Pa) const {
  FlowSolution s;
  const double q = reference_inflow_m3_s > 0.0 ? inflow_m3_s / reference_inflow_m3_s : 0.0;
  if (inflow_m3_s != 0.0 && reference_inflow_m3_s <= 0.0)
    throw InputError("flow basis: an inflow is requested but the basis has no inflow field");
  s.velocity_m_s = q * inflow.velocity_m_s;
  s.pressure_Pa = q * inflow.pressure_Pa;
  for (int i = 0; i < 3; ++i) {
    const double b = buoyancy_scale * gravity_m_s2(i) / reference_gravity_m_s2;
    s.velocity_m_s += b * buoyancy[i].velocity_m_s;
    s.pressure_Pa += b * buoyancy[i].pressure_Pa;
  }
  s.pressure_Pa.array() += outlet_pressure_Pa;
  s.report.method = "affine combination of 4 basis fields";
  return s;
}

FlowBasis compute_flow_basis(const StokesProblem& problem, double reference_inflow_m3_s,
                             const TemperatureField& temperature, double reference_gravity_m_s2) {
  if (!problem.params().hydrostatic_in_pressure)
    throw InputError("flow basis: the hydrostatic part rho g must be in the modified pressure "
                     "(FlowParams::hydrostatic_in_pressure), otherwise u is not affine in g and beta dT");
  if (!(reference_gravity_m_s2 > 0.0))
    throw InputError("flow basis: reference gravity must be positive (got " + std::to_string(reference_gravity_m_s2) +
                     " m/s^2)");
  if (!(reference_inflow_m3_s >= 0.0))
    throw InputError("flow basis: reference inflow must be >= 0 (got " + std::to_string(reference_inflow_m3_s) +
                     " m^3/s)");
  FlowBasis basis;
  basis.reference_inflow_m3_s = problem.boundaries().inflow.empty() ? 0.0 : reference_inflow_m3_s;
  basis.reference_gravity_m_s2 = reference_gravity_m_s2;

  // The four forcings in one batch: the Schur CG applies the factorised velocity block to
  // all of them at once (StokesProblem::solve_many).
  std::vector<FlowForcing> forcings(4);
  forcings[0].inflow_m3_s = basis.reference_inflow_m3_s;
  for (int i = 0; i < 3; ++i) {
    forcings[1 + i].gravity_m_s2 = reference_gravity_m_s2 * Eigen::Vector3d::Unit(i);
    forcings[1 + i].temperature = temperature;
  }
  std::vector<FlowSolution> solutions = problem.solve_many(forcings);
  basis.inflow = std::move(solutions[0]);
  for (int i = 0; i < 3; ++i) basis.buoyancy[i] = std::move(solutions[1 + i]);
  return basis;
}

}  // namespace aqueous::physics
