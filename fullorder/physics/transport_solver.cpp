// CVODE integration of the transport ODE and the mass balance (see transport_solver.hpp).
#include "aqueous/physics/transport_solver.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/sparse_solver.hpp"
#include "aqueous/time/refactorable_lu.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace aqueous::physics {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct TransportSolver::Impl {
  const TransportOperator* op = nullptr;
  TransportProblem problem;
  TransportSolverOptions options;
  int n = 0;            ///< concentration dofs
  int n_releases = 0;
  int i_out = 0, i_div = 0, i_sup = 0;  ///< indices of the scalar unknowns
  SparseMatrix mass_eff, A;
  Eigen::VectorXd q, d, mass_weights;  ///< outflow and divergence functionals, 1^T M
  std::vector<double> load_sums;       ///< 1^T l_j
  bool symmetric_mass = false;
  la::SpdSolver mass_spd;
  time::RefactorableLu mass_lu;
  time::RefactorableLu newton_lu;  ///< M_eff + gamma A, symbolic analysis once
  double gamma = 0.0;
  double initial_total = 0.0, reference_mass = 0.0;
  Eigen::VectorXd y0;
  double t0 = 0.0;
  std::optional<time::BdfIntegrator> integrator;
  TransportRunStats stats;

  Eigen::VectorXd mass_solve(const Eigen::VectorXd& b) const {
    return symmetric_mass ? mass_spd.solve(b) : mass_lu.solve(b);
  }

  /// Loads at time t for the reservoir masses in y: sum k m_k s_k + sum g_j(t) l_j.
  Eigen::VectorXd sources(double t, time::ConstVectorRef y) const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < n_releases; ++k) {
      const auto& r = problem.releases[k];
      b += (r.rate_1_s * y(n + k)) * r.distribution;
    }
    for (const auto& l : problem.loads) b += l.time_function(t) * l.load;
    return b;
  }

  void rhs(double t, time::ConstVectorRef y, time::VectorRef ydot) const {
    const auto c = y.head(n);
    const Eigen::VectorXd g = sources(t, y) - A * c;
    ydot.head(n) = mass_solve(g);
    for (int k = 0; k < n_releases; ++k) ydot(n + k) = -problem.releases[k].rate_1_s * y(n + k);
    ydot(i_out) = q.dot(c);
    ydot(i_div) = d.dot(c);
    double supplied = 0.0;
    for (std::size_t j = 0; j < problem.loads.size(); ++j)
      supplied += problem.loads[j].time_function(t) * load_sums[j];
    ydot(i_sup) = supplied;
  }

  void newton_setup(double gamma_new) {
    const auto t_start = std::chrono::steady_clock::now();
    SparseMatrix N = mass_eff + gamma_new * A;
    newton_lu.factorize(N);
    gamma = gamma_new;
    stats.factorisation_s += seconds_since(t_start);
  }

  void newton_solve(time::ConstVectorRef r, time::VectorRef x) const {
    Eigen::VectorXd b = mass_eff * r.head(n);
    for (int k = 0; k < n_releases; ++k) {
      const auto& rel = problem.releases[k];
      x(n + k) = r(n + k) / (1.0 + gamma * rel.rate_1_s);
      b += (gamma * rel.rate_1_s * x(n + k)) * rel.distribution;
    }
    const Eigen::VectorXd xc = newton_lu.solve(b);
    x.head(n) = xc;
    x(i_out) = r(i_out) + gamma * q.dot(xc);
    x(i_div) = r(i_div) + gamma * d.dot(xc);
    x(i_sup) = r(i_sup);
  }

  TransportState state(double t, const Eigen::VectorXd& y) const {
    TransportState s;
    s.t_s = t;
    s.concentration = y.head(n);
    s.in_fluid = mass_weights.dot(s.concentration);
    for (int k = 0; k < n_releases; ++k) {
      s.source_masses.push_back(y(n + k));
      s.in_sources += y(n + k);
    }
    s.cleared = y(i_out);
    s.created = y(i_div);
    s.supplied = y(i_sup);
    s.initial_total = initial_total;
    const double balance = s.in_fluid + s.cleared + s.in_sources - s.supplied - initial_total;
    s.mass_balance_error = std::abs(balance) / reference_mass;
    s.invariant_error = std::abs(balance - s.created) / reference_mass;
    return s;
  }
};

TransportSolver::TransportSolver(const TransportOperator& op, TransportProblem problem,
                                 TransportSolverOptions options, double t0_s)
    : impl_(std::make_unique<Impl>()) {
  const auto t_start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  m.op = &op;
  m.n = op.n_dofs();
  m.problem = std::move(problem);
  m.options = options;
  m.t0 = t0_s;
  TransportProblem& p = m.problem;
  if (!(p.diffusivity_m2_s > 0.0))
    throw InputError("transport: diffusivity must be > 0, got " + std::to_string(p.diffusivity_m2_s));
  if (p.initial_concentration.size() == 0) p.initial_concentration = Eigen::VectorXd::Zero(m.n);
  if (p.initial_concentration.size() != m.n)
    throw InputError("transport: initial concentration has " + std::to_string(p.initial_concentration.size()) +
                     " entries, expected " + std::to_string(m.n));
  for (const auto& r : p.releases) {
    if (!(r.rate_1_s > 0.0))
      throw InputError("transport: release '" + r.name + "' needs a positive rate, got " + std::to_string(r.rate_1_s));
    if (!(r.initial_mass >= 0.0))
      throw InputError("transport: release '" + r.name + "' has a negative mass " + std::to_string(r.initial_mass));
    if (r.distribution.size() != m.n)
      throw InputError("transport: release '" + r.name + "' distribution has " +
                       std::to_string(r.distribution.size()) + " entries, expected " + std::to_string(m.n));
  }
  for (const auto& l : p.loads) {
    if (!l.time_function) throw InputError("transport: a time-dependent load has no time function");
    if (l.load.size() != m.n) throw InputError("transport: a time-dependent load has the wrong size");
    m.load_sums.push_back(l.load.sum());
  }
  m.n_releases = static_cast<int>(p.releases.size());
  m.i_out = m.n + m.n_releases;
  m.i_div = m.i_out + 1;
  m.i_sup = m.i_out + 2;

  m.A = op.system_matrix(p.velocity_coefficients, p.diffusivity_m2_s, p.form);
  m.mass_eff = op.effective_mass();
  m.mass_eff.makeCompressed();
  m.q = op.outflow_functional(p.velocity_coefficients);
  m.d = p.form == AdvectionForm::advective ? op.divergence_functional(p.velocity_coefficients)
                                           : Eigen::VectorXd::Zero(m.n);
  m.mass_weights = op.mass() * Eigen::VectorXd::Ones(m.n);
  m.symmetric_mass = op.supg_mass().nonZeros() == 0;
  if (m.symmetric_mass)
    m.mass_spd.factorize(m.mass_eff);
  else
    m.mass_lu.factorize(m.mass_eff);

  const int size = m.i_sup + 1;
  m.y0 = Eigen::VectorXd::Zero(size);
  m.y0.head(m.n) = p.initial_concentration;
  for (int k = 0; k < m.n_releases; ++k) m.y0(m.n + k) = p.releases[k].initial_mass;
  m.initial_total = m.mass_weights.dot(p.initial_concentration);
  for (const auto& r : p.releases) m.initial_total += r.initial_mass;
  m.reference_mass = options.reference_mass > 0.0 ? options.reference_mass : std::abs(m.initial_total);
  if (!(m.reference_mass > 0.0))
    throw InputError("transport: no drug (zero initial mass and no reservoir): set a reference mass");

  time::BdfOptions bdf = options.bdf;
  const double c_ref = m.reference_mass / op.volume_m3();
  bdf.absolute_tolerances = Eigen::VectorXd::Constant(size, options.absolute_tolerance * m.reference_mass);
  bdf.absolute_tolerances.head(m.n).setConstant(options.absolute_tolerance * c_ref);

  time::OdeSystem system;
  system.size = size;
  system.rhs = [&m](double t, time::ConstVectorRef y, time::VectorRef ydot) { m.rhs(t, y, ydot); };
  system.newton_setup = [&m](double, time::ConstVectorRef, double gamma) { m.newton_setup(gamma); };
  system.newton_solve = [&m](time::ConstVectorRef r, time::VectorRef x) { m.newton_solve(r, x); };
  m.integrator.emplace(std::move(system), t0_s, m.y0, bdf);
  m.stats.setup_s = seconds_since(t_start);
}

TransportSolver::~TransportSolver() = default;
TransportSolver::TransportSolver(TransportSolver&&) noexcept = default;
TransportSolver& TransportSolver::operator=(TransportSolver&&) noexcept = default;

TransportState TransportSolver::initial_state() const { return impl_->state(impl_->t0, impl_->y0); }

TransportState TransportSolver::advance_to(double t_s) {
  Impl& m = *impl_;
  const auto t_start = std::chrono::steady_clock::now();
  const Eigen::VectorXd y = m.integrator->advance_to(t_s);
  m.stats.integration_s += seconds_since(t_start);
  TransportState s = m.state(t_s, y);
  m.stats.max_mass_balance_error = std::max(m.stats.max_mass_balance_error, s.mass_balance_error);
  m.stats.max_invariant_error = std::max(m.stats.max_invariant_error, s.invariant_error);
  if (!(s.mass_balance_error <= m.options.mass_balance_tolerance)) {
    std::ostringstream msg;
    msg.precision(10);
    msg << "transport: mass balance violated at t = " << t_s << " s: in-fluid " << s.in_fluid << " + cleared "
        << s.cleared << " + in-source " << s.in_sources << " - supplied " << s.supplied << " != initial "
        << s.initial_total << " (relative error " << s.mass_balance_error << " > tolerance "
        << m.options.mass_balance_tolerance << ")";
    if (s.invariant_error < 0.5 * s.mass_balance_error)
      msg << "; the advective form created " << s.created << " (div u_h not orthogonal to c_h): use the conservative form";
    throw SolverError(msg.str());
  }
  return s;
}

std::vector<TransportState> TransportSolver::solve(const std::vector<double>& output_times_s,
                                                   const std::function<void(const TransportState&)>& observer,
                                                   bool keep_states) {
  std::vector<TransportState> states;
  for (double t : output_times_s) {
    TransportState s = t == impl_->integrator->time() && t == impl_->t0 ? initial_state() : advance_to(t);
    if (observer) observer(s);
    if (keep_states) states.push_back(std::move(s));
  }
  return states;
}

TransportRunStats TransportSolver::stats() const {
  TransportRunStats s = impl_->stats;
  s.bdf = impl_->integrator->stats();
  return s;
}

const TransportOperator& TransportSolver::transport_operator() const { return *impl_->op; }

}  // namespace aqueous::physics
