// CVODE behind BdfIntegrator (see bdf_integrator.hpp). All SUNDIALS calls of
// the project live in this file.
#include "aqueous/time/bdf_integrator.hpp"

#include "aqueous/common/error.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include <cmath>
#include <exception>
#include <sstream>
#include <string>

namespace aqueous::time {

struct BdfIntegrator::Impl {
  OdeSystem system;
  BdfOptions options;
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNLinearSolver solver = nullptr;
  double t_out = 0.0;         ///< time of the last output
  double gamma_setup = 0.0;   ///< gamma of the last newton_setup
  long n_setups = 0;
  long n_solves = 0;
  long steps_at_setup = 0;    ///< CVODE step count at the last newton_setup
  std::exception_ptr error;   ///< first exception thrown by a hook
  std::string cvode_message;  ///< last message of CVODE's error handler

  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (solver) {
      solver->content = nullptr;
      SUNLinSolFreeEmpty(solver);
    }
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }

  void check(int flag, const char* call) const {
    if (flag < 0) {
      std::ostringstream s;
      s << "CVODE " << call << " failed (flag " << flag << ")";
      if (!cvode_message.empty()) s << ": " << cvode_message;
      throw SolverError(s.str());
    }
  }
};

namespace {

using Impl = BdfIntegrator::Impl;

Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}

/// Runs a hook; an exception is stored and reported to CVODE as unrecoverable (-1).
template <class F>
int guarded(Impl* impl, F&& hook) {
  try {
    hook();
    return 0;
  } catch (...) {
    if (!impl->error) impl->error = std::current_exception();
    return -1;
  }
}

int rhs_trampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* impl = static_cast<Impl*>(data);
  return guarded(impl, [&] { impl->system.rhs(t, view(y), view(ydot)); });
}

void error_handler(int /*code*/, const char* module, const char* function, char* message, void* data) {
  auto* impl = static_cast<Impl*>(data);
  impl->cvode_message = std::string(module) + "::" + function + ": " + message;
}

// ---- matrix-embedded linear solver: the caller's factorisation ----------
SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_MATRIX_EMBEDDED; }
SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }

/// Calls newton_setup for the current gamma (time and state from CVODE).
int refactor(Impl* impl, double gamma) {
  double t = 0.0;
  long steps = 0;
  N_Vector y = nullptr;
  if (CVodeGetCurrentTime(impl->cvode, &t) < 0 || CVodeGetCurrentState(impl->cvode, &y) < 0 ||
      CVodeGetNumSteps(impl->cvode, &steps) < 0)
    return SUNLS_MEM_FAIL;
  if (guarded(impl, [&] { impl->system.newton_setup(t, view(y), gamma); }) != 0) return SUNLS_PACKAGE_FAIL_UNREC;
  impl->gamma_setup = gamma;
  impl->steps_at_setup = steps;
  ++impl->n_setups;
  return SUNLS_SUCCESS;
}

// CVODE 6 never calls lsetup for a matrix-embedded solver (cvLsInitialize sets
// cv_lsetup = NULL and disables the solution scaling), so the decision to
// refactorise is taken here, with CVODE's own criteria for matrix-based
// solvers: first solve, |gamma/gamma_s - 1| > delta_gamma_max_setup, or
// max_steps_between_setups steps since the last setup.
int ls_solve(SUNLinearSolver S, SUNMatrix /*A*/, N_Vector x, N_Vector b, sunrealtype /*tol*/) {
  auto* impl = static_cast<Impl*>(S->content);
  double gamma = 0.0;
  long steps = 0;
  if (CVodeGetCurrentGamma(impl->cvode, &gamma) < 0 || CVodeGetNumSteps(impl->cvode, &steps) < 0)
    return SUNLS_MEM_FAIL;
  const BdfOptions& o = impl->options;
  const double dgmax = o.delta_gamma_max_setup > 0.0 ? o.delta_gamma_max_setup : 0.3;
  const bool stale = impl->n_setups == 0 || std::abs(gamma / impl->gamma_setup - 1.0) > dgmax ||
                     (o.max_steps_between_setups > 0 && steps - impl->steps_at_setup >= o.max_steps_between_setups);
  if (stale) {
    const int flag = refactor(impl, gamma);
    if (flag != SUNLS_SUCCESS) return flag;
  }
  if (guarded(impl, [&] { impl->system.newton_solve(view(b), view(x)); }) != 0) return SUNLS_PACKAGE_FAIL_UNREC;
  ++impl->n_solves;
  // Stale-gamma correction of CVODE's direct solvers (cvode_ls.c, scalesol).
  const double ratio = gamma / impl->gamma_setup;
  if (ratio != 1.0) N_VScale(2.0 / (1.0 + ratio), x, x);
  return SUNLS_SUCCESS;
}

int ls_free(SUNLinearSolver S) {
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

BdfIntegrator::BdfIntegrator(OdeSystem system, double t0, const Eigen::VectorXd& y0, const BdfOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!system.rhs || !system.newton_setup || !system.newton_solve)
    throw InputError("BdfIntegrator: rhs, newton_setup and newton_solve must all be set");
  if (system.size <= 0 || y0.size() != system.size)
    throw InputError("BdfIntegrator: initial state has " + std::to_string(y0.size()) + " entries, system size is " +
                     std::to_string(system.size));
  if (!(options.relative_tolerance > 0.0))
    throw InputError("BdfIntegrator: relative_tolerance must be > 0, got " + std::to_string(options.relative_tolerance));
  if (options.absolute_tolerances.size() == 0 ? !(options.absolute_tolerance > 0.0)
                                              : (options.absolute_tolerances.size() != system.size ||
                                                 !(options.absolute_tolerances.minCoeff() > 0.0)))
    throw InputError("BdfIntegrator: absolute tolerances must be > 0 (and one per unknown if given as a vector)");
  if (options.max_order < 1 || options.max_order > 5)
    throw InputError("BdfIntegrator: max_order must be in 1..5, got " + std::to_string(options.max_order));

  Impl& m = *impl_;
  m.system = std::move(system);
  m.options = options;
  m.t_out = t0;
  m.check(SUNContext_Create(nullptr, &m.context), "SUNContext_Create");
  m.y = N_VNew_Serial(m.system.size, m.context);
  if (!m.y) throw SolverError("CVODE: cannot allocate the state vector");
  view(m.y) = y0;

  m.cvode = CVodeCreate(CV_BDF, m.context);
  if (!m.cvode) throw SolverError("CVODE: CVodeCreate failed");
  m.check(CVodeSetErrHandlerFn(m.cvode, error_handler, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.cvode, rhs_trampoline, t0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData");
  if (options.absolute_tolerances.size() == 0) {
    m.check(CVodeSStolerances(m.cvode, options.relative_tolerance, options.absolute_tolerance), "CVodeSStolerances");
  } else {
    m.abstol = N_VNew_Serial(m.system.size, m.context);
    view(m.abstol) = options.absolute_tolerances;
    m.check(CVodeSVtolerances(m.cvode, options.relative_tolerance, m.abstol), "CVodeSVtolerances");
  }

  m.solver = SUNLinSolNewEmpty(m.context);
  if (!m.solver) throw SolverError("CVODE: cannot allocate the linear solver");
  m.solver->content = &m;
  m.solver->ops->gettype = ls_type;
  m.solver->ops->getid = ls_id;
  m.solver->ops->solve = ls_solve;
  m.solver->ops->free = ls_free;
  m.check(CVodeSetLinearSolver(m.cvode, m.solver, nullptr), "CVodeSetLinearSolver");

  m.check(CVodeSetMaxOrd(m.cvode, options.max_order), "CVodeSetMaxOrd");
  if (options.stability_limit_detection) m.check(CVodeSetStabLimDet(m.cvode, SUNTRUE), "CVodeSetStabLimDet");
  m.check(CVodeSetMaxNumSteps(m.cvode, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.initial_step > 0.0) m.check(CVodeSetInitStep(m.cvode, options.initial_step), "CVodeSetInitStep");
  if (options.max_step > 0.0) m.check(CVodeSetMaxStep(m.cvode, options.max_step), "CVodeSetMaxStep");
}

BdfIntegrator::~BdfIntegrator() = default;
BdfIntegrator::BdfIntegrator(BdfIntegrator&&) noexcept = default;
BdfIntegrator& BdfIntegrator::operator=(BdfIntegrator&&) noexcept = default;

Eigen::VectorXd BdfIntegrator::advance_to(double t_out) {
  Impl& m = *impl_;
  if (!(t_out > m.t_out))
    throw InputError("BdfIntegrator: output time " + std::to_string(t_out) + " is not after the current time " +
                     std::to_string(m.t_out));
  if (m.options.stop_at_outputs) m.check(CVodeSetStopTime(m.cvode, t_out), "CVodeSetStopTime");
  double t_reached = m.t_out;
  const int flag = CVode(m.cvode, t_out, m.y, &t_reached, CV_NORMAL);
  if (m.error) {
    std::exception_ptr e = m.error;
    m.error = nullptr;
    std::rethrow_exception(e);
  }
  if (flag < 0) {
    std::ostringstream s;
    s << "CVODE failed at t = " << t_reached << " on the way to " << t_out << " (flag " << flag << ")";
    if (!m.cvode_message.empty()) s << ": " << m.cvode_message;
    throw SolverError(s.str());
  }
  m.t_out = t_out;
  return view(m.y);
}

double BdfIntegrator::time() const { return impl_->t_out; }

BdfStats BdfIntegrator::stats() const {
  const Impl& m = *impl_;
  BdfStats s;
  CVodeGetNumSteps(m.cvode, &s.steps);
  CVodeGetNumRhsEvals(m.cvode, &s.rhs_evaluations);
  CVodeGetNumNonlinSolvIters(m.cvode, &s.newton_iterations);
  CVodeGetNumNonlinSolvConvFails(m.cvode, &s.newton_convergence_failures);
  CVodeGetNumErrTestFails(m.cvode, &s.error_test_failures);
  CVodeGetLastOrder(m.cvode, &s.last_order);
  CVodeGetLastStep(m.cvode, &s.last_step);
  s.linear_setups = m.n_setups;
  s.linear_solves = m.n_solves;
  return s;
}

}  // namespace aqueous::time
