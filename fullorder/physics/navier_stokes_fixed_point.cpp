// Navier-Stokes by Anderson-accelerated fixed point on the Stokes factorisation,
// see navier_stokes_fixed_point.hpp.
#include "aqueous/physics/navier_stokes_fixed_point.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/cell_values.hpp"
#include "aqueous/la/anderson.hpp"

#include <chrono>
#include <sstream>

namespace aqueous::physics {

Eigen::VectorXd convection_load(const fem::FESpace& V, const Eigen::VectorXd& u, double density_kg_m3) {
  const int n2 = V.n_dofs();
  if (u.size() != 3 * n2) throw InputError("convection load: velocity size does not match the space");
  Eigen::VectorXd load(3 * n2);
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd ui = u.segment(i * n2, n2);
    // (4) rho ((w.grad) u_i, phi) with w = u
    load.segment(i * n2, n2) = fem::assemble_cell_vector(V, 5, [&](const fem::CellValues& v, Eigen::VectorXd& local) {
      const auto dofs = v.dofs();
      for (int q = 0; q < v.n_points(); ++q) {
        Eigen::Vector3d w = Eigen::Vector3d::Zero();
        Eigen::Vector3d grad_ui = Eigen::Vector3d::Zero();
        for (int a = 0; a < v.n_dofs(); ++a) {
          for (int j = 0; j < 3; ++j) w(j) += v.shape(q, a) * u(j * n2 + dofs[a]);
          grad_ui += ui(dofs[a]) * v.gradients(q).row(a).transpose();
        }
        local.noalias() += (density_kg_m3 * v.jxw(q) * w.dot(grad_ui)) * v.shape_values(q);
      }
    });
  }
  return load;
}

NavierStokesSolution solve_navier_stokes_fixed_point(const StokesProblem& problem, const FlowForcing& forcing,
                                                     const FlowSolution* start,
                                                     const FixedPointNavierStokesOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& V = problem.velocity_space();
  const double rho = problem.params().density_kg_m3;
  NavierStokesSolution ns;
  FlowSolution current = start ? *start : problem.solve(forcing);
  Eigen::VectorXd x = current.velocity_m_s;  // the iterate the convection is evaluated on
  la::AndersonMixer mixer(options.anderson_depth);
  FlowForcing f = forcing;
  int schur_iterations = 0;
  for (int k = 1;; ++k) {
    f.load_N = -convection_load(V, x, rho);  // move (4) to the right-hand side
    if (forcing.load_N.size() != 0) f.load_N += forcing.load_N;
    FlowSolution next = problem.solve(f);
    schur_iterations += next.report.iterations;
    const double norm = next.velocity_m_s.norm();
    const double change = norm > 0.0 ? (next.velocity_m_s - current.velocity_m_s).norm() / norm : 0.0;
    ns.history.push_back(change);
    x = mixer.next(x, next.velocity_m_s);
    current = std::move(next);
    if (change <= options.relative_tolerance) break;
    if (k == options.max_iterations) {
      std::ostringstream os;
      os << "Navier-Stokes fixed-point iteration did not converge in " << k << " iterations: relative change " << change
         << " reached, " << options.relative_tolerance << " requested";
      throw SolverError(os.str());
    }
  }
  ns.solution = std::move(current);
  ns.solution.report.method =
      "Navier-Stokes fixed point on the Stokes factorisation (Anderson " + std::to_string(options.anderson_depth) + ")";
  ns.solution.report.iterations = schur_iterations;
  ns.solution.report.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ns;
}

}  // namespace aqueous::physics
