#pragma once
// Time integration of the semi-discrete transport problem of transport.hpp
// with CVODE (time/bdf_integrator.hpp), and the mass balance.
//
// Unknowns y = [c (n dofs) | m_k (one per release reservoir) | m_out | m_div | m_sup]:
//   M_eff c' = -A c + sum_k k_k m_k s_k + sum_j g_j(t) l_j     (eq. 4, semi-discrete)
//   m_k'     = -k_k m_k                                        (eq. 5; the lens reservoir of eq. 6-7)
//   m_out'   =  q . c              cleared through the outlet  (q = outflow functional)
//   m_div'   =  d . c              created by -div u_h in the advective form (d = 0 if conservative)
//   m_sup'   =  sum_j g_j(t) 1^T l_j   supplied by explicitly time-dependent loads (tests)
// with M_eff = M + M_s and A = sum_i a_i (C_i [- Div_i] + S_i) + D (K + K_s).
// Because 1^T M_eff = 1^T M, 1^T A = q^T - d^T, 1^T s_k = 1, the weighted sum
//   w.y = int c_h + sum_k m_k + m_out - m_div - m_sup
// has w.f(t, y) = 0 for every y: a linear invariant. BDF with Newton
// preserves linear invariants whatever the step, order or Newton tolerance
// (each Newton correction x = (I - gamma J)^-1 r has w.x = w.r = 0, since w.J = 0),
// so the bookkeeping identity
//   in-fluid + cleared + in-source - created - supplied = initial total (the dose)
// holds to round-off (TransportState::invariant_error). The physical balance of
// in-fluid + cleared + in-source - supplied = dose, then fails exactly
// by the drug the advective form creates; its relative error is checked at
// every output time and above mass_balance_tolerance (default 1e-6) throws
// SolverError. It passes for the conservative form with any c, and for the
// advective form with P1 c on the Taylor-Hood mesh: there d = 1^T Div vanishes
// because (q, div u_h) = 0 for every P1 q (tests/physics/test_transport_eye.cpp).
// What the check guards is the discretisation (a non-conservative operator, a
// source vector that does not sum to 1, a lost outflow term), not CVODE's
// accuracy: that is controlled by rtol/atol.
//
// CVODE needs y' = f(t, y), so f = M_eff^-1 (...) costs one solve with the
// factorised M_eff (LU once; CHOLMOD without SUPG) per right-hand side; the
// Newton system (I - gamma J) x = r is solved as
//   x_k = r_k / (1 + gamma k_k),
//   (M_eff + gamma A) x_c = M_eff r_c + gamma sum_k k_k s_k x_k      (UMFPACK LU per setup,
//                                                                    time/refactorable_lu.hpp),
//   x_out = r_out + gamma q . x_c,  x_div = r_div + gamma d . x_c,  x_sup = r_sup.
// Tolerances: rtol as given; atol = absolute_tolerance * c_ref on c (c_ref =
// reference mass / fluid volume) and absolute_tolerance * reference mass on the
// scalar masses.
//
// Cost (2 cores shared with other jobs, load average 6-10): `normal` eye mesh,
// P1 (25 796 dofs), upright flow, t* in [0, 2] with 200 outputs, rtol 1e-5:
// injection 70 s (1045 steps, 1577 Newton iterations, 38 factorisations of
// 0.4 s, 335 MB), implant 116 s (944 / 1550 / 32), lens 66 s (727 / 1094 / 33);
// about 2 LU solves of ~20 ms per Newton iteration dominate. P2 on `tiny`
// (11 582 dofs) already takes 65 s: P2 is for verification on small meshes.
//
// Not implemented: an IDA (DAE, no M_eff solve) back end; time-dependent
// velocity (saccades); iterative linear solvers for large P2 meshes.
#include "aqueous/physics/transport.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/time/bdf_integrator.hpp"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aqueous::physics {

/// An explicitly time-dependent load g(t) l (manufactured solutions, tests).
struct TimeDependentLoad {
  std::function<double(double t_s)> time_function;  ///< g(t)
  Eigen::VectorXd load;                             ///< l (e.g. TransportOperator::load of a density)
};

/// One run: flow, diffusivity, form and sources (the operator stays fixed).
struct TransportProblem {
  Eigen::VectorXd velocity_coefficients;   ///< a_i of u = sum a_i u_i (size n_velocity_terms)
  double diffusivity_m2_s = 0.0;           ///< D > 0
  AdvectionForm form = AdvectionForm::conservative;
  Eigen::VectorXd initial_concentration;   ///< c(0) (empty: zero); injection_bolus() for the injection route
  std::vector<ReleaseSource> releases;     ///< implant / lens reservoirs
  std::vector<TimeDependentLoad> loads;    ///< explicit loads
};

struct TransportSolverOptions {
  time::BdfOptions bdf;                    ///< rtol, order, stop_at_outputs...; its atol fields are ignored
  double absolute_tolerance = 1e-8;        ///< relative to c_ref / the reference mass (see file comment)
  double reference_mass = 0.0;             ///< 0: the initial total (dose); needed when that is 0
  double mass_balance_tolerance = 1e-6;    ///< fatal check at every output
};

/// The state and the mass balance at one output time.
struct TransportState {
  double t_s = 0.0;
  Eigen::VectorXd concentration;           ///< c_h coefficients
  double in_fluid = 0.0;                   ///< int c_h dx
  double cleared = 0.0;                    ///< int_0^t q . c dt (through the outlet)
  double in_sources = 0.0;                 ///< sum_k m_k (undissolved / not yet released)
  std::vector<double> source_masses;       ///< m_k per reservoir
  double created = 0.0;                    ///< int_0^t int (div u_h) c dx dt (advective form only)
  double supplied = 0.0;                   ///< by explicit loads
  double initial_total = 0.0;              ///< int c_h(0) + sum m_k(0) (the dose)
  double mass_balance_error = 0.0;         ///< |in_fluid + cleared + in_sources - supplied - initial| / reference
  double invariant_error = 0.0;            ///< the same with - created: round-off
};

struct TransportRunStats {
  time::BdfStats bdf;
  double max_mass_balance_error = 0.0;
  double max_invariant_error = 0.0;
  double setup_s = 0.0;          ///< matrices and M_eff factorisation
  double factorisation_s = 0.0;  ///< total time in (M_eff + gamma A) factorisations
  double integration_s = 0.0;    ///< total time in advance_to
};

class TransportSolver {
public:
  /// Builds A, factorises M_eff and sets up CVODE at t0.
  /// @param[in] op  must outlive the solver
  /// @throws InputError for a non-positive D, wrong sizes, a reservoir with k <= 0 or m0 < 0,
  ///         an empty time function, or a zero reference mass
  /// @throws SolverError if a factorisation fails
  TransportSolver(const TransportOperator& op, TransportProblem problem, TransportSolverOptions options = {},
                  double t0_s = 0.0);
  ~TransportSolver();
  TransportSolver(TransportSolver&&) noexcept;
  TransportSolver& operator=(TransportSolver&&) noexcept;

  /// State at t0.
  TransportState initial_state() const;
  /// Integrates to t_s (exactly, see time/bdf_integrator.hpp) and checks the mass balance.
  /// @throws SolverError if CVODE fails or the mass balance error exceeds the tolerance
  TransportState advance_to(double t_s);
  /// initial_state (if times start after t0, it is not included) and advance_to every time;
  /// observer (optional) sees each state as it is computed.
  std::vector<TransportState> solve(const std::vector<double>& output_times_s,
                                    const std::function<void(const TransportState&)>& observer = {},
                                    bool keep_states = true);
  TransportRunStats stats() const;
  const TransportOperator& transport_operator() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aqueous::physics
