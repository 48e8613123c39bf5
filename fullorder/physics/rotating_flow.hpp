#pragma once
// Transient Navier-Stokes-Brinkman flow in the eye's rotating frame, eq. (8) of
// ../shared/paper.md §2.2 (saccades), on the Taylor-Hood discretisation of
// physics/stokes.hpp:
//
//   rho (du/dt + (u.grad) u + 2 w x u + w x (w x r) + w' x r) + (mu/K) u 1_porous
//     = -grad p + mu Lap u + rho g(t) [1 - beta (T - T_ref)],    div u = 0,
//
// u the velocity relative to the eye, r = x - x_c from the centre of rotation,
// w(t) = omega(t) e about a fixed axis e, g(t) the gravity seen from the eye
// (rotated by -theta(t) about e). The walls rotate with the eye, so the mesh and
// the boundary conditions of the steady problem do not change.
//
// Pressure. As in the steady model the gradients are moved into the pressure: the
// unknown is P = p - rho g(t).x - (rho/2)|w x r|^2 (the centrifugal force
// rho w x (w x r) = -grad (rho/2)|w x r|^2 is a gradient). This makes rigid
// co-rotation an exact discrete solution, which a P1 pressure cannot represent
// against the quadratic centrifugal potential as a body force (the option
// centrifugal_in_pressure = false assembles it as a body force instead). The
// Euler force -rho w' x r has curl -2 rho w' and is the body force that drives
// the flow; the Boussinesq term uses g(t) with the frozen temperature of eq. (3).
//
// Time scheme: BDF2 with variable steps (ratio q = dt_n / dt_(n-1)),
//   (a0 u^(n+1) + a1 u^n + a2 u^(n-1)) / dt_n,   a0 = (1+2q)/(1+q), a1 = -(1+q), a2 = q^2/(1+q),
// started with u^(-1) = u^0 (the steady flow before the saccade, exact history).
// Convection explicit with second-order extrapolation u* = (1+q) u^n - q u^(n-1):
// rho ((u*.grad) u*, v) on the right-hand side (IMEX BDF2, CFL-limited, the
// perturbations are slow compared with the mesh/step ratio), minus the steady
// flow's own convection so that the steady Stokes flow u_s of the same posture
// is the exact steady state at w = 0 (the steady model of stokes.hpp is Stokes;
// Re ~ 0.5).
//
// Coriolis, two treatments (RotatingFlowOptions::coriolis):
//  - extrapolated (default): 2 rho w^(n+1) x u* on the right-hand side with the same
//    second-order extrapolation u* as the convection, so the scheme stays second
//    order (tested by step halving) and each step is one solve. Explicit in a skew
//    term whose size is 2 |w| dt / a0 (0.02 for a 50 deg saccade at D/100).
//  - implicit (the reference): 2 rho w^(n+1) x u^(n+1) in the operator, solved by
//    defect correction on the factorisation (Anderson mixing), contraction
//    ~2 |w| dt / a0, a few solves per step.
// One factorisation per time-step size: the Stokes-Brinkman operator with the
// reaction 1.5 rho / dt of the constant-step BDF2 (FlowParams::reaction_kg_m3_s: the
// mass term is a uniform Brinkman term). A step whose ratio q != 1 (the first step
// of a new dt) has a0 != 1.5: the difference (a0 - 1.5) rho/dt (u, v) joins the
// defect correction (contraction |a0 - 1.5| / 1.5 = 0.11 for q = 2), so the dt
// level needs no second factorisation (RotatingFlowOptions::reuse_factorisation =
// false factorises the exact a0 of every step, the reference). Only
// kept_factorisations are kept (default one: the previous one is released before the
// next is made; the LU of coarse is GBs).
//
// Not implemented: a moving axis (Listing's law), temperature advection, a
// mesh-moving (ALE) formulation.
#include "aqueous/physics/saccade_kinematics.hpp"
#include "aqueous/physics/stokes.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <array>
#include <memory>
#include <utility>
#include <vector>

namespace aqueous::physics {

/// The rotation of the eye frame.
struct RotatingFrame {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();    ///< unit rotation axis e in mesh coordinates
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero(); ///< centre of rotation x_c [m]
  std::function<SaccadeState(double t_s)> motion;     ///< theta, omega, omega_dot of t (about e, right-handed)
};

/// How the Coriolis term 2 rho w x u is advanced (see the file comment).
enum class CoriolisTreatment { extrapolated, implicit };

struct RotatingFlowOptions {
  double coriolis_tolerance = 1e-6;  ///< defect correction: ||du_k|| <= tol max(||u_k - u_s||, 1e-6 ||u_s||)
  int max_corrections = 40;
  CoriolisTreatment coriolis = CoriolisTreatment::extrapolated;
  bool reuse_factorisation = true;      ///< one factorisation per dt (see the file comment)
  int kept_factorisations = 1;          ///< how many step sizes keep their factorisation (>= 1; 2 when
                                        ///< the steps alternate between two sizes, repeated saccades)
  int anderson_depth = 3;
  bool convection = true;               ///< the (u.grad) u term (explicit, extrapolated)
  bool centrifugal_in_pressure = true;  ///< see the file comment
  FlowSolverOptions solver;             ///< of each Stokes-Brinkman factorisation
  /// An extra body force f(x, t) [N/m^3] on the right-hand side of eq. (8), taken at each
  /// step's new time like the Euler force. The eye has none; manufactured solutions need it.
  std::function<Eigen::Vector3d(const Eigen::Vector3d& x_m, double t_s)> body_force_N_m3;
};

/// The steady state the run starts from and returns to.
struct SteadyState {
  FlowForcing forcing;             ///< inflow, gravity at theta = 0, temperature, outlet pressure (no body_force/load)
  Eigen::VectorXd velocity_m_s;    ///< u_s (3 n2)
  Eigen::VectorXd pressure_Pa;     ///< P_s (n1)
};

struct RotatingStepReport {
  int corrections = 0;      ///< solves of this step (1 without defect correction)
  int cg_iterations = 0;    ///< Schur CG iterations summed over the solves (0 for direct)
  bool factorised = false;  ///< a new factorisation was made for this step
  double setup_s = 0.0;     ///< its wall time
  double solve_s = 0.0;     ///< wall time of the step (assembly + solves)
};

class RotatingFlowSolver {
public:
  /// @param[in] velocity_space, pressure_space  Taylor-Hood spaces; must outlive this object
  /// @param[in] params  steady parameters (reaction_kg_m3_s must be 0; the solver sets it per step)
  /// @throws InputError for a zero axis, a missing motion, reaction != 0, or the
  ///         inputs StokesProblem rejects
  RotatingFlowSolver(const fem::FESpace& velocity_space, const fem::FESpace& pressure_space, FlowParams params,
                     FlowBoundaries boundaries, RotatingFrame frame, SteadyState steady,
                     RotatingFlowOptions options = {});
  ~RotatingFlowSolver();

  /// Advances from time_s() to time_s() + dt.
  /// @throws InputError for dt <= 0; SolverError if the Coriolis correction or a CG does not converge
  RotatingStepReport step(double dt_s);

  double time_s() const { return t_; }
  const Eigen::VectorXd& velocity() const { return u_; }
  const Eigen::VectorXd& pressure() const { return p_; }
  const Eigen::VectorXd& steady_velocity() const { return steady_.velocity_m_s; }
  /// (1/2) rho int |u - u_s|^2 dx [J].
  double perturbation_kinetic_energy_J() const;
  /// (1/2) rho int |u|^2 dx of a field [J].
  double kinetic_energy_J(const Eigen::VectorXd& velocity_m_s) const;
  int n_factorisations() const { return n_factorisations_; }
  /// Linear solver of the factorisation in use (automatic resolved; automatic before the first step).
  FlowSolverKind solver_kind() const {
    return problems_.empty() ? options_.solver.kind : problems_.back().second->solver_kind();
  }
  /// Gravity in the eye frame at time t: g0 rotated by -theta(t) about the axis.
  Eigen::Vector3d gravity_at(double t_s) const;

private:
  const StokesProblem& problem_for(double reaction, RotatingStepReport& report);
  void assemble_unit_loads(const StokesProblem& problem);
  Eigen::VectorXd mass_apply(const Eigen::VectorXd& u) const;      ///< (u, v) per component
  Eigen::VectorXd coriolis_apply(const Eigen::VectorXd& u, double omega) const;  ///< (2 rho w x u, v)

  const fem::FESpace* velocity_space_;
  const fem::FESpace* pressure_space_;
  FlowParams params_;
  FlowBoundaries boundaries_;
  RotatingFrame frame_;
  SteadyState steady_;
  RotatingFlowOptions options_;

  Eigen::SparseMatrix<double> mass_;        ///< scalar P2 mass (phi_j, phi_i)
  Eigen::VectorXd euler_unit_load_;         ///< (-rho e x r, v): the Euler load for omega_dot = 1
  Eigen::VectorXd centrifugal_unit_load_;   ///< (-rho e x (e x r), v) for omega = 1 (body-force option)
  std::array<Eigen::VectorXd, 3> buoyancy_unit_load_;  ///< Boussinesq load for g = e_i
  Eigen::VectorXd steady_convection_;       ///< N(u_s)
  /// The kept factorisations by reaction [kg/(m^3 s)], the most recently used last.
  std::vector<std::pair<double, std::unique_ptr<StokesProblem>>> problems_;
  int n_factorisations_ = 0;

  double t_ = 0.0, dt_prev_ = 0.0;
  Eigen::VectorXd u_, u_prev_, p_;
};

}  // namespace aqueous::physics
