// Reduced operators, sources and the exact online solve: affine
// recombination equals direct projection; the full basis (r = n) reproduces the
// full-order TransportSolver to solver precision; the local injection initial
// condition equals the global one; cubic interpolation is exact for cubics; the
// modal and matrix-exponential paths agree, also at resonance (k = eigenvalue).
#include "aqueous/common/error.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/online/lti_solver.hpp"
#include "aqueous/rom/offline/pod.hpp"
#include "aqueous/rom/reduced_operators.hpp"
#include "aqueous/rom/offline/route_training.hpp"
#include "aqueous/rom/sources.hpp"
#include "aqueous/rom/offline/transport_adapter.hpp"
#include "rom_test_utils.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

namespace aqueous {
namespace {

Eigen::MatrixXd random_m_orthonormal(const rom::SparseMatrix& M, int r, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd V(M.rows(), r);
  for (Eigen::Index i = 0; i < V.size(); ++i) V.data()[i] = g(gen);
  rom::m_orthonormalise(V, M);
  return V;
}

TEST(RomOperators, AffineRecombinationEqualsDirectProjection) {
  const test::BoxTransport box(5, 1.0, 0.7, 0.01);
  const rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  const Eigen::MatrixXd Phi = random_m_orthonormal(ops.mass, 12, 3);
  const rom::ReducedOperators red = rom::project(ops, Phi);
  EXPECT_LT((red.mass - Eigen::MatrixXd::Identity(12, 12)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::MatrixXd Mdirect = Phi.transpose() * (box.op->effective_mass() * Phi);
  EXPECT_LT((red.effective_mass() - Mdirect).norm() / Mdirect.norm(), 1e-13);
  for (auto form : {physics::AdvectionForm::conservative, physics::AdvectionForm::advective}) {
    const Eigen::Vector2d a(0.8, -1.7);
    const double D = 0.023;
    const Eigen::MatrixXd direct = Phi.transpose() * (box.op->system_matrix(a, D, form) * Phi);
    const Eigen::MatrixXd recombined = red.system_matrix(a, D, form);
    std::printf("affine recombination (%s): relative difference %.2e\n",
                form == physics::AdvectionForm::conservative ? "conservative" : "advective",
                (recombined - direct).norm() / direct.norm());
    EXPECT_LT((recombined - direct).norm() / direct.norm(), 1e-13);
    // and the plain-data copy recombines like the operator itself
    EXPECT_LT((ops.system_matrix(a, D, form) - box.op->system_matrix(a, D, form)).norm(), 1e-14);
  }
  const Eigen::Vector2d a(0.8, -1.7);
  const Eigen::VectorXd q = Phi.transpose() * box.op->outflow_functional(a);
  EXPECT_LT((red.outflow_functional(a) - q).norm() / q.norm(), 1e-13);
  const Eigen::VectorXd d = Phi.transpose() * box.op->divergence_functional(a);
  EXPECT_LT((red.created_functional(a, rom::AdvectionForm::advective) - d).norm(), 1e-12 * (1.0 + d.norm()));
  // the affine terms of the estimator sum to A as well
  const Eigen::VectorXd theta = rom::affine_coefficients(a, 0.023, rom::AdvectionForm::advective);
  rom::SparseMatrix sum = theta(0) * rom::affine_term(ops, 0);
  for (int k = 1; k < theta.size(); ++k) sum += theta(k) * rom::affine_term(ops, k);
  EXPECT_LT((sum - box.op->system_matrix(a, 0.023, physics::AdvectionForm::advective)).norm(), 1e-13 * sum.norm());
}

TEST(RomSources, CubicStencilIsExactForCubicsAndRefusesOutside) {
  const std::vector<double> grid = {-60, -45, -35, -20, 0, 10, 30, 60};
  auto f = [](double x) { return 2.0 - 0.3 * x + 0.01 * x * x - 2e-4 * x * x * x; };
  for (double x : {-60.0, -52.5, -40.0, -1.0, 0.0, 17.0, 59.0, 60.0}) {
    const rom::InterpolationStencil s = rom::cubic_stencil(grid, x);
    double v = 0.0, sum = 0.0;
    for (int k = 0; k < s.n; ++k) {
      v += s.weight[k] * f(grid[s.index[k]]);
      sum += s.weight[k];
    }
    EXPECT_EQ(s.n, 4);
    EXPECT_NEAR(v, f(x), 1e-10 * std::abs(f(x)) + 1e-12);
    EXPECT_NEAR(sum, 1.0, 1e-13);
  }
  EXPECT_THROW(rom::cubic_stencil(grid, 61.0), InputError);
  EXPECT_THROW(rom::cubic_stencil(grid, -70.0), InputError);
}

/// A box with an M-orthonormal random basis, and the bolus of the injection tests.
struct BolusBox {
  test::BoxTransport box{10, 1.0, 0.7, 0.01};
  const rom::SparseMatrix& M = box.op->mass();
  Eigen::MatrixXd Phi = random_m_orthonormal(M, 20, 5);
  rom::MeshData mesh = rom::mesh_data(box.mesh);
  double R = 0.08, dose = 3.0;
};

TEST(RomSources, LocalInjectionInitialConditionEqualsGlobal) {
  const BolusBox b;
  const auto& [box, M, Phi, mesh, R, dose] = b;
  const rom::InjectionProjector proj(mesh, M, Phi, R);
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.3, 0.41, 0.52), Eigen::Vector3d(0.02, 0.5, 0.97)}) {
    const Eigen::VectorXd c0 = physics::injection_bolus(*box.op, x0, R, dose);
    const Eigen::VectorXd global = Phi.transpose() * (M * c0);
    const rom::InjectionProjector::Result local = proj.project(x0, dose);
    const double norm2 = c0.dot(M * c0);
    std::printf("injection IC at (%.2f, %.2f, %.2f): %d of %d vertices, |a0 local - global| / |a0| = %.2e, "
                "norm^2 relative difference %.2e\n",
                x0.x(), x0.y(), x0.z(), local.n_local, mesh.n_vertices(), (local.reduced - global).norm() / global.norm(),
                std::abs(local.norm_squared - norm2) / norm2);
    EXPECT_LT((local.reduced - global).norm() / global.norm(), 1e-10);
    EXPECT_NEAR(local.norm_squared / norm2, 1.0, 1e-10);
    EXPECT_LT(local.n_local, mesh.n_vertices() / 3);
    EXPECT_GE(local.cell, 0);
  }
  EXPECT_THROW(proj.project(Eigen::Vector3d(1.2, 0.5, 0.5), dose), InputError);  // outside
  EXPECT_THROW(proj.project(Eigen::Vector3d(0.5, 0.5, 0.5), -1.0), InputError);
  const rom::InjectionProjector tiny_bolus(mesh, M, Phi, 1e-4);
  EXPECT_THROW(tiny_bolus.project(Eigen::Vector3d(0.55, 0.55, 0.55), dose), InputError);  // unresolved
}

TEST(RomSources, BolusOnACoreKnowsItsDistanceToTheFullBolus) {
  const BolusBox b;
  const auto& [box, M, Phi, mesh, R, dose] = b;
  const rom::InjectionProjector full(mesh, M, Phi, R);
  const Eigen::Vector3d x0(0.3, 0.41, 0.52);
  const Eigen::VectorXd c0 = physics::injection_bolus(*box.op, x0, R, dose);
  EXPECT_EQ(full.project(x0, dose).tail_norm, 0.0);
  double previous = 0.0;
  for (double core : {4.5, 3.0, 2.0}) {
    const rom::InjectionProjector proj(mesh, M, Phi, R, core);
    const rom::InjectionProjector::Result r = proj.project(x0, dose);
    Eigen::VectorXd c_core = Eigen::VectorXd::Zero(c0.size());
    for (std::size_t m = 0; m < r.dofs.size(); ++m) c_core(r.dofs[m]) = r.values(static_cast<Eigen::Index>(m));
    const Eigen::VectorXd d = c0 - c_core;
    const double distance = std::sqrt(d.dot(M * d)), c0_norm = std::sqrt(c0.dot(M * c0));
    const double tail_mass = c0.dot(M * Eigen::VectorXd::Ones(c0.size())) - c_core.dot(M * Eigen::VectorXd::Ones(c0.size()));
    std::printf("bolus core %.1f R: %d vertices, ||c0 - c0_core||_M / ||c0||_M = %.2e, bound %.2e; tail %.2e of the dose\n",
                core, r.n_local, distance / c0_norm, r.tail_norm / c0_norm, r.tail_mass_fraction);
    EXPECT_LE(distance, r.tail_norm);                  // a bound ...
    EXPECT_LE(r.tail_norm, 3.0 * distance);            // ... and not a loose one
    EXPECT_GT(r.tail_norm, previous);                  // the smaller the core, the larger
    EXPECT_NEAR(tail_mass, 0.0, 1e-12 * dose);         // the core bolus keeps the dose
    EXPECT_NEAR(r.norm_squared, c_core.dot(M * c_core), 1e-12 * r.norm_squared);
    EXPECT_LT((r.reduced - Phi.transpose() * (M * c_core)).norm(), 1e-12 * r.reduced.norm());
    // the M-projection of c0 differs from that of the core bolus by at most the bound (Bessel)
    EXPECT_LE((Phi.transpose() * (M * d)).norm(), r.tail_norm);
    previous = r.tail_norm;
  }
  // a0 of the bolus on a smaller core than the values': its projection-error bound holds
  const rom::InjectionProjector proj(mesh, M, Phi, R, 4.5);
  for (double inner : {4.5, 3.0, 2.0}) {
    const rom::InjectionProjector::Result r = proj.project(x0, dose, true, inner);
    const Eigen::VectorXd e0 = c0 - Phi * r.reduced;
    const double truth = std::sqrt(e0.dot(M * e0));
    std::printf("a0 on %.1f R: %d of %d vertices, ||c0 - Phi a0||_M = %.4e, bound %.4e\n", inner, r.n_reduced,
                r.n_local, truth, r.projection_error);
    EXPECT_LE(truth, r.projection_error);
    if (inner >= 3.0) {
      EXPECT_LE(r.projection_error, 1.01 * truth);  // small against the projection error
    }
    EXPECT_EQ(r.values.size(), r.n_local);       // the values stay on the bolus' core
  }
  // the bolus on inner cores, beside a0 on its own: each is the bolus of a projector with that core
  const rom::InjectionProjector::Result nested = proj.project(x0, dose, true, 3.0, {3.5, 2.0});
  ASSERT_EQ(nested.inner.size(), 2u);
  for (const auto& in : nested.inner) {
    const rom::InjectionProjector::Result alone = rom::InjectionProjector(mesh, M, Phi, R, in.radii).project(x0, dose);
    EXPECT_EQ(in.dofs, alone.dofs) << in.radii;
    EXPECT_LT((in.values - alone.values).norm(), 1e-13 * alone.values.norm()) << in.radii;
    EXPECT_NEAR(in.tail_norm, alone.tail_norm, 1e-12 * alone.tail_norm) << in.radii;
  }
  const rom::InjectionProjector::Result a0_alone = proj.project(x0, dose, true, 3.0);
  EXPECT_EQ(nested.projection_error, a0_alone.projection_error);  // the inner cores change nothing else
  EXPECT_EQ(nested.values, a0_alone.values);
  EXPECT_THROW(proj.project(x0, dose, true, 0.0, {0.5}), InputError);
  EXPECT_THROW(proj.project(x0, dose, true, 0.0, {4.5}), InputError);
  EXPECT_THROW(rom::InjectionProjector(mesh, M, Phi, R, 0.5), InputError);
  EXPECT_THROW(rom::InjectionProjector(mesh, M, Phi, R, 7.0), InputError);
}

TEST(RomSolve, ModalAndExponentialPathsAgreeAlsoAtResonance) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int r = 8;
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(r, r), A(r, r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) {
      M(i, j) += 0.05 * u(gen);
      A(i, j) = 0.5 * u(gen);
    }
  A += 2.0 * Eigen::MatrixXd::Identity(r, r);  // stable, with complex eigenvalues
  const rom::LtiPropagator modal(M, A);
  const rom::LtiPropagator expm(M, A, 0.0);  // max condition 0: always the exponential path
  ASSERT_TRUE(modal.modal());
  ASSERT_FALSE(expm.modal());
  int n_complex = 0;
  for (int j = 0; j < r; ++j) n_complex += modal.eigenvalues()(j).imag() != 0.0;
  EXPECT_GT(n_complex, 0);
  // V^-1 in zeta's layout (Re and Im of a pair in its two rows) inverts the coordinate map
  ASSERT_EQ(modal.to_modal().rows(), r);
  EXPECT_LT((modal.to_modal() * modal.coordinate_map() - Eigen::MatrixXd::Identity(r, r)).norm(), 1e-12 * r);
  EXPECT_EQ(expm.to_modal().size(), 0);
  Eigen::VectorXd a0(r), b(r);
  for (int i = 0; i < r; ++i) {
    a0(i) = u(gen);
    b(i) = u(gen);
  }
  const std::vector<double> times = {0.0, 0.1, 0.35, 1.0, 2.5, 7.0};
  // rates: generic, and equal to a real eigenvalue (resonance), if there is one
  std::vector<double> rates = {0.37};
  for (int j = 0; j < r; ++j)
    if (modal.eigenvalues()(j).imag() == 0.0 && modal.eigenvalues()(j).real() > 0.0) {
      rates.push_back(modal.eigenvalues()(j).real());
      rates.push_back(modal.eigenvalues()(j).real() * (1.0 + 1e-9));
      break;
    }
  for (double k : rates) {
    const std::vector<rom::ReducedRelease> rel = {{k, 1.3, b}};
    const Eigen::MatrixXd x1 = modal.states(modal.coordinates(a0, rel, times));
    const Eigen::MatrixXd x2 = expm.states(expm.coordinates(a0, rel, times));
    std::printf("LTI k = %.6f: modal vs expm max difference %.2e (cond V %.1f)\n", k, (x1 - x2).cwiseAbs().maxCoeff(),
                modal.eigenvector_condition());
    EXPECT_LT((x1 - x2).cwiseAbs().maxCoeff(), 1e-11 * std::max(1.0, x2.cwiseAbs().maxCoeff()));
    // uniform output times take the recurrence path
    std::vector<double> uniform;
    for (int n = 0; n <= 200; ++n) uniform.push_back(0.035 * n);
    const Eigen::MatrixXd u1 = modal.states(modal.coordinates(a0, rel, uniform));
    const Eigen::MatrixXd u2 = expm.states(expm.coordinates(a0, rel, uniform));
    EXPECT_LT((u1 - u2).cwiseAbs().maxCoeff(), 1e-11 * std::max(1.0, u2.cwiseAbs().maxCoeff()));
    // the ODE holds: M a' + A a = k m b, checked by central differences at t = 1
    const double h = 1e-5;
    const Eigen::MatrixXd xs = modal.states(modal.coordinates(a0, rel, {1.0 - h, 1.0, 1.0 + h}));
    const Eigen::VectorXd lhs = M * (xs.col(2) - xs.col(0)) / (2 * h) + A * xs.col(1);
    EXPECT_LT((lhs - k * 1.3 * std::exp(-k) * b).norm(), 1e-6 * b.norm());
    // exact time integral of a functional
    const Eigen::VectorXd w = b.reverse();
    const Eigen::MatrixXd z = modal.coordinates(a0, rel, times);
    const Eigen::VectorXd I = modal.integral_functional(w, z, a0, rel, times);
    // reference: composite Simpson on a fine grid
    std::vector<double> fine;
    const int nf = 20000;
    for (int i = 0; i <= nf; ++i) fine.push_back(7.0 * i / nf);
    const Eigen::MatrixXd xf = modal.states(modal.coordinates(a0, rel, fine));
    double simpson = 0.0;
    for (int i = 0; i <= nf; ++i) simpson += (i == 0 || i == nf ? 1 : (i % 2 ? 4 : 2)) * w.dot(xf.col(i));
    simpson *= 7.0 / nf / 3.0;
    EXPECT_NEAR(I(times.size() - 1), simpson, 1e-9 * std::abs(simpson) + 1e-12);
  }
}

/// Implant on the box: a rod on a circle around the box centre (angle in degrees).
physics::Rod box_rod(double angle_deg) {
  const double phi = angle_deg * M_PI / 180.0;
  physics::Rod rod;
  rod.centre_m = Eigen::Vector3d(0.5 + 0.25 * std::cos(phi), 0.5 + 0.25 * std::sin(phi), 0.5);
  rod.axis = Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0.0);
  rod.length_m = 0.3;
  rod.diameter_m = 0.12;
  return rod;
}

TEST(RomSolve, FreeDecaySumIsTheSumOfTheQuadraticFormOverTheTrajectory) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int r = 9;
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(r, r), A(r, r), W(r, r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) {
      M(i, j) += 0.05 * u(gen);
      A(i, j) = 0.8 * u(gen);
      W(i, j) = u(gen);
    }
  A += 1.5 * Eigen::MatrixXd::Identity(r, r);  // stable, with complex eigenvalues
  const rom::LtiPropagator p(M, A);
  ASSERT_TRUE(p.modal());
  int n_complex = 0;
  for (int j = 0; j < r; ++j) n_complex += p.eigenvalues()(j).imag() != 0.0;
  EXPECT_GT(n_complex, 0);
  const Eigen::MatrixXd G = W.transpose() * W;  // as V_R^T V_R: symmetric positive
  const double h = 0.3;
  for (int steps : {1, 2, 3, 7, 8, 37, 201}) {
    std::vector<double> times;
    for (int j = 0; j < steps; ++j) times.push_back(j * h);
    const Eigen::MatrixXd S = p.free_decay_sum(G, h, steps);
    double worst = 0.0;
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd a0(r);
      for (int i = 0; i < r; ++i) a0(i) = u(gen);
      const Eigen::MatrixXd zeta = p.coordinates(a0, {}, times);  // zeta_j = T^j zeta_0
      double direct = 0.0;
      for (int j = 0; j < steps; ++j) direct += zeta.col(j).dot(G * zeta.col(j));
      const double by_sum = zeta.col(0).dot(S * zeta.col(0));
      worst = std::max(worst, std::abs(by_sum - direct) / direct);
    }
    std::printf("free decay sum over %d steps: relative difference to the trajectory's sum %.2e\n", steps, worst);
    EXPECT_LT(worst, 1e-12) << steps;
    EXPECT_LT((S - S.transpose()).norm(), 1e-12 * S.norm());
  }
  // the truncated free decay: the coordinates it keeps are the trajectory's, to the bit; what it
  // drops is within its bound, and the bound within the tolerance of the column
  {
    const int steps = 60;
    std::vector<double> times;
    for (int j = 0; j < steps; ++j) times.push_back(j * h);
    Eigen::VectorXd a0(r), weights(r);
    for (int i = 0; i < r; ++i) a0(i) = u(gen), weights(i) = 1.0 + 0.5 * u(gen);
    const Eigen::MatrixXd zeta = p.coordinates(a0, {}, times);
    for (double tolerance : {1e-8, 1e-3}) {
      const rom::LtiPropagator::TruncatedDecay d = p.free_decay_truncated(a0, h, steps, weights, tolerance);
      EXPECT_EQ(d.prefix(0), r);
      EXPECT_LT(d.prefix(steps - 1), r);  // the fast modes are dropped at the end
      EXPECT_LE((d.last - zeta.col(steps - 1)).norm(), 1e-14 * zeta.col(steps - 1).norm());
      for (int n = 0; n < steps; ++n) {
        const int k = d.prefix(n);
        EXPECT_EQ((d.zeta.col(n).head(k) - zeta.col(n).head(k)).cwiseAbs().maxCoeff(), 0.0) << n;
        if (k < r) {
          EXPECT_EQ(d.zeta.col(n).tail(r - k).cwiseAbs().maxCoeff(), 0.0) << n;  // left zero
        }
        const double dropped = zeta.col(n).tail(r - k).cwiseAbs().dot(weights.tail(r - k));
        const double total = zeta.col(n).cwiseAbs().dot(weights);
        EXPECT_LE(dropped, d.tail(n) * (1.0 + 1e-12) + 1e-300) << n;
        EXPECT_LE(d.tail(n), tolerance * total) << n;
      }
    }
  }
  EXPECT_THROW(p.free_decay_sum(G, h, 0), InputError);
  EXPECT_THROW(p.free_decay_sum(Eigen::MatrixXd::Identity(2, 2), h, 3), InputError);
  EXPECT_THROW(rom::LtiPropagator(M, A, 0.0).free_decay_sum(G, h, 3), InputError);  // no modal path
}

TEST(RomSolve, FullBasisReproducesTheFullOrder) {
  const test::BoxTransport box(4, 1.0, 0.7, 0.02);
  const rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  const int n = ops.n_dofs();
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n);
  rom::m_orthonormalise(Phi, ops.mass);
  ASSERT_EQ(Phi.cols(), n);
  rom::BuildOptions build;
  build.reference = {box.reference_coefficients, box.diffusivity_m2_s, rom::AdvectionForm::conservative};
  const rom::MeshData mesh = rom::mesh_data(box.mesh);
  const std::vector<double> times = {0.0, 0.05, 0.2, 0.5, 1.0, 2.0};
  physics::TransportSolverOptions so;
  so.bdf.relative_tolerance = 1e-10;
  so.absolute_tolerance = 1e-12;
  so.bdf.stop_at_outputs = true;
  const double dose = 2.0;
  for (rom::Route route : {rom::Route::injection, rom::Route::implant}) {
    rom::RouteSources src;
    src.injection_radius_m = 0.2;
    src.implant_angles_deg = {-30, -10, 10, 30};
    const auto& op = *box.op;
    src.implant_distribution = [&op](double angle) {
      return physics::implant_release(op, box_rod(angle), 0.03, 1.0, 1.0).distribution;
    };
    const rom::RouteModel model = rom::build_route_model(route, Phi, ops, src, build);
    rom::RouteEvaluator ev(model, &mesh, &ops.mass);
    rom::Query q;
    q.dose = dose;
    q.times_s = times;
    q.keep_states = true;
    q.timescale_s = 0.3;
    q.location_deg = 10.0;  // a grid angle: s_I = s exactly
    q.location_m = Eigen::Vector3d(0.3, 0.45, 0.5);
    const rom::QueryResult res = ev.evaluate(q);
    physics::TransportProblem problem;
    problem.velocity_coefficients = box.reference_coefficients;
    problem.diffusivity_m2_s = box.diffusivity_m2_s;
    if (route == rom::Route::injection)
      problem.initial_concentration = physics::injection_bolus(op, q.location_m, 0.2, dose);
    else
      problem.releases = {physics::implant_release(op, box_rod(10.0), 0.03, dose, q.timescale_s)};
    physics::TransportSolver solver(op, problem, so);
    const std::vector<physics::TransportState> states = solver.solve(times);
    ASSERT_EQ(states.size(), times.size());
    Eigen::MatrixXd full(n, static_cast<Eigen::Index>(times.size()));
    double max_cleared = 0.0, max_source = 0.0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      full.col(static_cast<Eigen::Index>(k)) = states[k].concentration;
      max_cleared = std::max(max_cleared, std::abs(states[k].cleared - res.cleared[k]) / dose);
      max_source = std::max(max_source, std::abs(states[k].in_sources - res.in_source[k]) / dose);
    }
    const rom::TrueError te = rom::true_error(model, res, full, ops.mass, dose);
    std::printf("full basis (%s, r = n = %d): relative L2 error %.2e, max retention error %.2e, max cleared error "
                "%.2e, mass balance %.1e, modal path %d, estimate %.2e (residual max %.2e), %.3f ms\n",
                std::string(rom::to_string(route)).c_str(), n, te.relative_field_error, te.max_retention_error,
                max_cleared, res.mass_balance_error, 1, res.relative_field_error,
                *std::max_element(res.residual_norm.begin(), res.residual_norm.end()), res.solve_s * 1e3);
    EXPECT_LT(te.relative_field_error, 1e-6);
    EXPECT_LT(te.max_retention_error, 1e-7);
    EXPECT_LT(max_cleared, 1e-7);
    EXPECT_LT(max_source, 1e-10);
    EXPECT_LT(res.mass_balance_error, 1e-10);
    EXPECT_LT(res.relative_field_error, 1e-5);  // no residual with the full basis
    EXPECT_TRUE(res.warnings.empty());
  }
}

}  // namespace
}  // namespace aqueous

namespace aqueous {
namespace {

/// Online cost at r = 100 with 200 output times (printed, not asserted: no timed
/// assertions). The basis is random: only the sizes matter here.
TEST(RomSolve, OnlineCostAtRank100With200Times) {
  const test::BoxTransport box(8, 1.0, 0.7, 0.02);
  const rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  for (int rank : {50, 100}) {
  Eigen::MatrixXd Phi = random_m_orthonormal(ops.mass, rank, 9);
  rom::BuildOptions build;
  build.reference = {box.reference_coefficients, box.diffusivity_m2_s, rom::AdvectionForm::conservative};
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(ops.n_dofs());
    for (int i = k; i < ops.n_dofs(); i += 4) w(i) = 1.0;
    build.outputs.push_back({"q" + std::to_string(k + 1), ops.mass * w, (ops.mass * w).sum()});
  }
  rom::RouteSources src;
  src.lens_distribution = physics::lens_release(*box.op, {box.mesh.boundary_tag("zmax")}, 1.0, 1.0).source.distribution;
  const auto t0 = std::chrono::steady_clock::now();
  const rom::RouteModel model = rom::build_route_model(rom::Route::lens, Phi, ops, src, build);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rom::RouteEvaluator ev(model);
  rom::Query q;
  for (int n = 0; n < 200; ++n) q.times_s.push_back(0.01 * n);
  q.timescale_s = 0.5;
  const auto t1 = std::chrono::steady_clock::now();
  (void)ev.evaluate(q);  // first query: eigen-decomposition and residual form of the flow
  const double first_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  double with_estimate = 0.0, without = 0.0;
  const int repeats = 50;
  for (int k = 0; k < repeats; ++k) {
    q.timescale_s = 0.2 + 0.01 * k;
    q.estimate = true;
    with_estimate += ev.evaluate(q).solve_s;
    q.estimate = false;
    without += ev.evaluate(q).solve_s;
  }
  std::printf("online cost, r = %d, 200 times: %.3f ms per query with the estimate, %.3f ms without; first query "
              "(flow set-up) %.1f ms; offline build on %d dofs %.2f s\n",
              model.rank(), 1e3 * with_estimate / repeats, 1e3 * without / repeats, 1e3 * first_s, ops.n_dofs(), build_s);
  }
  SUCCEED();
}

}  // namespace
}  // namespace aqueous
