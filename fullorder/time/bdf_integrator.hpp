#pragma once
// Error-controlled variable-order BDF integration of y' = f(t, y) with
// SUNDIALS CVODE (Hindmarsh et al. 2005, ACM TOMS 31:363), behind
// std::function hooks so the integrator never sees a mesh (STYLE.md).
//
// The caller supplies
//   rhs            ydot = f(t, y)
//   newton_setup   prepare x = (I - gamma J)^-1 r, J ~ df/dy, for the current gamma
//   newton_solve   x = (I - gamma_s J)^-1 r with the gamma_s of the last setup
// CVODE sees a "matrix-embedded" SUNLinearSolver (no SUNMatrix): the caller's
// factorisation is the matrix. CVODE 6 never calls lsetup for such a solver,
// so the wrapper calls newton_setup itself, before a solve, with CVODE's
// criteria for its matrix-based solvers: the first solve, gamma changed by
// more than delta_gamma_max_setup (0.3) since the last setup, or
// max_steps_between_setups steps (default: never, right for a constant J;
// set it for a nonlinear f). Between setups gamma drifts; as CVODE does for
// its own direct solvers, the solution is scaled by 2 / (1 + gamma/gamma_s)
// (cvode_ls.c, "scalesol"), which keeps the Newton correction consistent.
// A Newton convergence failure makes CVODE cut the step, which changes gamma
// beyond the threshold and so refactorises.
// For a mass-matrix system M y' = g(t, y) the caller writes f = M^-1 g and
// solves (M - gamma dg/dy) x = M r (physics/transport_solver.cpp does this).
//
// Output times are exact either way: by default CVODE steps past a requested
// time and returns its Nordsieck interpolant there (CV_NORMAL; the interpolant
// has the order of the method, its error is within the tolerances); with
// stop_at_outputs, CVodeSetStopTime makes a step end on every output time.
// The stop time cuts the step before each output and gamma jumps twice per
// output: with 200 outputs on the `tiny` eye (injection, t* in [0, 2], rtol
// 1e-6) it took 393 factorisations instead of 42, for the same accuracy.
//
// BDF orders 3-5 are not A-stable; for advection-dominated problems (Jacobian
// eigenvalues near the imaginary axis) CVODE's stability limit detection
// (CVodeSetStabLimDet, on by default here) lowers the order instead of
// cutting the step: `tiny` eye injection at rtol 1e-4, 705 steps instead of 2793.
//
// Exceptions thrown by a hook are caught, CVODE is told the failure is
// unrecoverable, and the exception is rethrown from advance_to().
#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>

namespace aqueous::time {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

/// The ODE y' = f(t, y) and its Newton-system solver.
struct OdeSystem {
  int size = 0;  ///< number of unknowns
  /// ydot = f(t, y); ydot arrives sized, contents undefined.
  std::function<void(double t, ConstVectorRef y, VectorRef ydot)> rhs;
  /// Prepares newton_solve for (I - gamma J) at time t, state y.
  std::function<void(double t, ConstVectorRef y, double gamma)> newton_setup;
  /// x = (I - gamma_s J)^-1 r (gamma_s of the last newton_setup); x arrives sized.
  std::function<void(ConstVectorRef r, VectorRef x)> newton_solve;
};

struct BdfOptions {
  double relative_tolerance = 1e-6;    ///< CVODE reltol
  double absolute_tolerance = 1e-12;   ///< scalar abstol (used when absolute_tolerances is empty)
  Eigen::VectorXd absolute_tolerances; ///< per-component abstol (size of the system), optional
  int max_order = 5;                   ///< 1..5
  long max_steps = 100000;             ///< per advance_to call
  double initial_step = 0.0;           ///< 0: CVODE's estimate
  double max_step = 0.0;               ///< 0: unlimited
  int max_steps_between_setups = 0;    ///< 0: only on gamma changes (constant Jacobian)
  double delta_gamma_max_setup = 0.0;  ///< 0: CVODE's default 0.3
  bool stop_at_outputs = false;        ///< CVodeSetStopTime at every output (else CVODE's interpolant there)
  bool stability_limit_detection = true;   ///< CVodeSetStabLimDet: BDF order reduction near the
                                           ///< stability limit (orders 3-5 are not A-stable; advection-
                                           ///< dominated transport: 4x fewer steps at rtol 1e-4)
};

/// Cumulative CVODE counters.
struct BdfStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long linear_setups = 0;        ///< newton_setup calls (factorisations)
  long linear_solves = 0;        ///< newton_solve calls
  long newton_iterations = 0;
  long newton_convergence_failures = 0;
  long error_test_failures = 0;
  int last_order = 0;
  double last_step = 0.0;
};

class BdfIntegrator {
public:
  /// Sets up CVODE (BDF, Newton) at (t0, y0).
  /// @param[in] system   hooks; all three must be set; copied
  /// @param[in] y0       size system.size
  /// @throws InputError for a missing hook, a size mismatch, non-positive
  ///         tolerances or an order outside 1..5
  /// @throws SolverError if CVODE cannot be initialised
  BdfIntegrator(OdeSystem system, double t0, const Eigen::VectorXd& y0, const BdfOptions& options = {});
  ~BdfIntegrator();
  BdfIntegrator(BdfIntegrator&&) noexcept;
  BdfIntegrator& operator=(BdfIntegrator&&) noexcept;
  BdfIntegrator(const BdfIntegrator&) = delete;
  BdfIntegrator& operator=(const BdfIntegrator&) = delete;

  /// Integrates to t_out (> the last output time) and returns y(t_out).
  /// @throws InputError if t_out is not after the current output time
  /// @throws SolverError if CVODE fails (message has its return code and text)
  /// @throws whatever a hook threw
  Eigen::VectorXd advance_to(double t_out);
  /// Time of the last output (t0 before the first advance_to).
  double time() const;
  BdfStats stats() const;

  struct Impl;  ///< opaque SUNDIALS state (public only for the C callbacks of the .cpp)

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace aqueous::time
