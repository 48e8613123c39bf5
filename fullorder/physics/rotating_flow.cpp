// Rotating-frame transient flow of eq. (8): BDF2, extrapolated convection, Coriolis
// extrapolated or by defect correction on the Stokes-Brinkman factorisation of the
// step size (rotating_flow.hpp).
#include "aqueous/physics/rotating_flow.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/assembly.hpp"
#include "aqueous/la/anderson.hpp"
#include "aqueous/physics/navier_stokes_fixed_point.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

namespace aqueous::physics {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr int kDirectLimit = 250000;  // unknowns up to which FlowSolverKind::automatic means direct LU here

}  // namespace

RotatingFlowSolver::~RotatingFlowSolver() = default;

RotatingFlowSolver::RotatingFlowSolver(const fem::FESpace& velocity_space, const fem::FESpace& pressure_space,
                                       FlowParams params, FlowBoundaries boundaries, RotatingFrame frame,
                                       SteadyState steady, RotatingFlowOptions options)
    : velocity_space_(&velocity_space),
      pressure_space_(&pressure_space),
      params_(std::move(params)),
      boundaries_(std::move(boundaries)),
      frame_(std::move(frame)),
      steady_(std::move(steady)),
      options_(options) {
  if (!(frame_.axis.norm() > 0.0)) throw InputError("rotating flow: the rotation axis is zero");
  frame_.axis.normalize();
  if (!frame_.motion) throw InputError("rotating flow: no motion theta(t) given");
  if (params_.reaction_kg_m3_s != 0.0)
    throw InputError("rotating flow: FlowParams::reaction_kg_m3_s must be 0 (the time step sets it)");
  if (!params_.hydrostatic_in_pressure)
    throw InputError("rotating flow: the hydrostatic part must be in the pressure (FlowParams::hydrostatic_in_pressure)");
  const int n2 = velocity_space.n_dofs();
  if (steady_.velocity_m_s.size() != 3 * n2 || steady_.pressure_Pa.size() != pressure_space.n_dofs())
    throw InputError("rotating flow: the steady state has the wrong size");
  if (steady_.forcing.body_force_N_m3 || steady_.forcing.load_N.size() != 0)
    throw InputError("rotating flow: the steady forcing must not carry an extra body force or load");

  mass_ = fem::assemble_mass(velocity_space, 1.0);
  steady_convection_ = options_.convection ? convection_load(velocity_space, steady_.velocity_m_s, params_.density_kg_m3)
                                           : Eigen::VectorXd::Zero(3 * n2);
  u_ = steady_.velocity_m_s;
  u_prev_ = u_;
  p_ = steady_.pressure_Pa;
}

void RotatingFlowSolver::assemble_unit_loads(const StokesProblem& problem) {
  // With the steady operator's load assembly (quadrature degree 5); each step combines
  // them with omega_dot(t), omega(t)^2 and g(t).
  const double rho = params_.density_kg_m3;
  const Eigen::Vector3d e = frame_.axis, xc = frame_.centre_m;
  FlowForcing f;
  f.body_force_N_m3 = [rho, e, xc](const Eigen::Vector3d& x) -> Eigen::Vector3d { return -rho * e.cross(x - xc); };
  euler_unit_load_ = problem.load_vector(f);
  f.body_force_N_m3 = [rho, e, xc](const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return -rho * e.cross(e.cross(x - xc));
  };
  centrifugal_unit_load_ = problem.load_vector(f);
  for (int i = 0; i < 3; ++i) {
    FlowForcing b;
    b.temperature = steady_.forcing.temperature;
    b.gravity_m_s2 = Eigen::Vector3d::Unit(i);
    buoyancy_unit_load_[i] = problem.load_vector(b);
  }
}

const StokesProblem& RotatingFlowSolver::problem_for(double reaction, RotatingStepReport& report) {
  for (auto it = problems_.begin(); it != problems_.end(); ++it)
    if (it->first == reaction) {
      std::rotate(it, it + 1, problems_.end());  // most recently used last
      return *problems_.back().second;
    }
  // release before factorising: at most kept_factorisations in memory (the LU of coarse is GBs)
  const auto kept = static_cast<std::size_t>(std::max(1, options_.kept_factorisations));
  while (problems_.size() >= kept) problems_.erase(problems_.begin());
  const auto t0 = Clock::now();
  FlowParams p = params_;
  p.reaction_kg_m3_s = reaction;
  FlowSolverOptions so = options_.solver;
  if (so.kind == FlowSolverKind::automatic) {
    // Hundreds of solves per factorisation: the LU's cheap solves win over Schur CG up to
    // where its fill becomes too large (eye, coarse: 2.2e5 unknowns; normal, 5.5e5, is
    // beyond the memory of this machine, docs/validation.md).
    const int n = 3 * velocity_space_->n_dofs() + pressure_space_->n_dofs();
    so.kind = n <= kDirectLimit ? FlowSolverKind::direct : FlowSolverKind::schur_cg;
  }
  problems_.emplace_back(reaction, std::make_unique<StokesProblem>(*velocity_space_, *pressure_space_, p, boundaries_, so));
  report.factorised = true;
  report.setup_s += seconds_since(t0);
  ++n_factorisations_;
  return *problems_.back().second;
}

Eigen::VectorXd RotatingFlowSolver::mass_apply(const Eigen::VectorXd& u) const {
  const int n2 = velocity_space_->n_dofs();
  Eigen::VectorXd out(3 * n2);
  for (int i = 0; i < 3; ++i) out.segment(i * n2, n2) = mass_ * u.segment(i * n2, n2);
  return out;
}

Eigen::VectorXd RotatingFlowSolver::coriolis_apply(const Eigen::VectorXd& u, double omega) const {
  const int n2 = velocity_space_->n_dofs();
  const Eigen::Vector3d& e = frame_.axis;
  const auto ux = u.segment(0, n2), uy = u.segment(n2, n2), uz = u.segment(2 * n2, n2);
  Eigen::VectorXd exu(3 * n2);  // e x u, component blocks
  exu.segment(0, n2) = e.y() * uz - e.z() * uy;
  exu.segment(n2, n2) = e.z() * ux - e.x() * uz;
  exu.segment(2 * n2, n2) = e.x() * uy - e.y() * ux;
  return (2.0 * params_.density_kg_m3 * omega) * mass_apply(exu);
}

Eigen::Vector3d RotatingFlowSolver::gravity_at(double t) const {
  const double theta = frame_.motion(t).theta_rad;
  return Eigen::AngleAxisd(-theta, frame_.axis) * steady_.forcing.gravity_m_s2;
}

double RotatingFlowSolver::kinetic_energy_J(const Eigen::VectorXd& u) const {
  return 0.5 * params_.density_kg_m3 * u.dot(mass_apply(u));
}

double RotatingFlowSolver::perturbation_kinetic_energy_J() const { return kinetic_energy_J(u_ - steady_.velocity_m_s); }

RotatingStepReport RotatingFlowSolver::step(double dt) {
  if (!(dt > 0.0)) throw InputError("rotating flow: time step must be positive (got " + std::to_string(dt) + " s)");
  const auto t0 = Clock::now();
  RotatingStepReport report;
  const double rho = params_.density_kg_m3;
  const double q = dt_prev_ > 0.0 ? dt / dt_prev_ : 1.0;  // first step: u^(-1) = u^0, the steady history
  const double a0 = (1.0 + 2.0 * q) / (1.0 + q), a1 = -(1.0 + q), a2 = q * q / (1.0 + q);  // BDF2
  const double t1 = t_ + dt;
  const SaccadeState s = frame_.motion(t1);
  const double reaction = a0 * rho / dt;
  const double factorised = options_.reuse_factorisation ? 1.5 * rho / dt : reaction;  // a0(q = 1) = 3/2
  const StokesProblem& problem = problem_for(factorised, report);
  if (euler_unit_load_.size() == 0) assemble_unit_loads(problem);

  const Eigen::VectorXd u_star = (1.0 + q) * u_ - q * u_prev_;  // second-order extrapolation
  Eigen::VectorXd base = -(rho / dt) * mass_apply(a1 * u_ + a2 * u_prev_);  // BDF2 history
  base += s.omega_dot_rad_s2 * euler_unit_load_;                          // Euler force -rho w' x r
  if (!options_.centrifugal_in_pressure) base += s.omega_rad_s * s.omega_rad_s * centrifugal_unit_load_;
  const Eigen::Vector3d g = gravity_at(t1);
  for (int i = 0; i < 3; ++i)
    if (g(i) != 0.0) base += g(i) * buoyancy_unit_load_[i];  // Boussinesq with the rotated g
  if (options_.body_force_N_m3) {
    FlowForcing extra;
    extra.body_force_N_m3 = [&f = options_.body_force_N_m3, t1](const Eigen::Vector3d& x) { return f(x, t1); };
    base += problem.load_vector(extra);
  }
  if (options_.convection)                                  // explicit, minus the steady flow's own
    base -= convection_load(*velocity_space_, u_star, rho) - steady_convection_;
  const bool implicit_coriolis = options_.coriolis == CoriolisTreatment::implicit && s.omega_rad_s != 0.0;
  if (options_.coriolis == CoriolisTreatment::extrapolated && s.omega_rad_s != 0.0)
    base -= coriolis_apply(u_star, s.omega_rad_s);  // 2 rho w^(n+1) x u*, second order like u*

  FlowForcing forcing;
  forcing.inflow_m3_s = steady_.forcing.inflow_m3_s;
  forcing.outlet_pressure_Pa = steady_.forcing.outlet_pressure_Pa;
  forcing.prescribed_velocity_m_s = steady_.forcing.prescribed_velocity_m_s;

  // What the factorised operator lacks: the reaction of a step-ratio change and the
  // implicit Coriolis term.
  const double d_reaction = reaction - factorised;
  auto defect = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd d = implicit_coriolis ? coriolis_apply(x, s.omega_rad_s) : Eigen::VectorXd::Zero(x.size());
    if (d_reaction != 0.0) d += d_reaction * mass_apply(x);
    return d;
  };
  FlowSolution sol;
  if (!implicit_coriolis && d_reaction == 0.0) {
    forcing.load_N = base;
    sol = problem.solve(forcing);
    report.corrections = 1;
    report.cg_iterations = sol.report.iterations;
  } else {
    // x = G(x), G(x) = solve(base - defect(x)), from x_0 = u*.
    la::AndersonMixer mixer(options_.anderson_depth);
    Eigen::VectorXd x = u_star;
    const double floor = 1e-6 * steady_.velocity_m_s.norm();
    for (int k = 1;; ++k) {
      forcing.load_N = base - defect(x);
      sol = problem.solve(forcing);
      report.corrections = k;
      report.cg_iterations += sol.report.iterations;
      const double change = (sol.velocity_m_s - x).norm();
      const double scale = std::max((sol.velocity_m_s - steady_.velocity_m_s).norm(), floor);
      if (change <= options_.coriolis_tolerance * scale) break;
      if (k == options_.max_corrections) {
        std::ostringstream os;
        os << "rotating flow: the defect correction (Coriolis, step ratio) did not converge in " << k
           << " solves at t = " << t1 << " s: relative change " << change / scale << ", "
           << options_.coriolis_tolerance << " requested";
        throw SolverError(os.str());
      }
      x = mixer.next(x, sol.velocity_m_s);
    }
  }
  u_prev_ = std::move(u_);
  u_ = std::move(sol.velocity_m_s);
  p_ = std::move(sol.pressure_Pa);
  t_ = t1;
  dt_prev_ = dt;
  report.solve_s = seconds_since(t0);
  return report;
}

}  // namespace aqueous::physics
