// Training from snapshot files and the error estimate on a small box
// with an outlet: a ROM trained on one route reproduces a training snapshot
// within its POD tolerance; on parameters it was not trained at, the estimate
// bounds the true error (effectivities printed), for the implant (angle and
// timescale), the injection (point) and the lens (timescale).
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/offline/bolus_transients.hpp"
#include "aqueous/rom/output_adjoint.hpp"
#include "aqueous/rom/offline/pod.hpp"
#include "aqueous/rom/offline/route_training.hpp"
#include "aqueous/rom/storage/snapshot_store.hpp"
#include "aqueous/rom/offline/transport_adapter.hpp"
#include "rom_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace aqueous {
namespace {

physics::Rod box_rod(double angle_deg) {
  const double phi = angle_deg * M_PI / 180.0;
  physics::Rod rod;
  rod.centre_m = Eigen::Vector3d(0.5 + 0.25 * std::cos(phi), 0.5 + 0.25 * std::sin(phi), 0.5);
  rod.axis = Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0.0);
  rod.length_m = 0.3;
  rod.diameter_m = 0.12;
  return rod;
}

constexpr double kSmoothing = 0.04, kRadius = 0.15, kDose = 1.0;

/// Box problem, its full-order runs and their snapshot files.
struct TrainingBox {
  test::BoxTransport box{7, 1.0, 1.0, 0.01};
  rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  rom::MeshData mesh = rom::mesh_data(box.mesh);
  std::vector<rom::OutputFunctional> outputs;
  // one folder per test that builds the box: ctest runs the tests as parallel processes,
  // and output_dir() empties the folder it returns
  std::filesystem::path dir =
      test::output_dir(std::string("train-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());

  TrainingBox() {
    // four quadrants (x, y split at 0.5) with nodal indicators: w = M chi
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd chi(ops.n_dofs());
      for (int i = 0; i < ops.n_dofs(); ++i) {
        const auto& x = box.mesh.vertices[i];
        chi(i) = ((x.x() >= 0.5) == (k & 1)) && ((x.y() >= 0.5) == ((k >> 1) & 1)) ? 1.0 : 0.0;
      }
      rom::OutputFunctional f;
      f.name = std::string("q").append(std::to_string(k + 1));
      f.weights = ops.mass * chi;
      f.volume_m3 = f.weights.sum();
      outputs.push_back(f);
    }
  }
  std::vector<double> times(double t_end, int n) const {
    std::vector<double> t;
    for (int k = 0; k <= n; ++k) t.push_back(t_end * k / n);
    return t;
  }
  Eigen::MatrixXd solve(const physics::TransportProblem& problem, const std::vector<double>& t) const {
    physics::TransportSolverOptions so;
    so.bdf.relative_tolerance = 1e-8;
    so.absolute_tolerance = 1e-10;
    physics::TransportSolver solver(*box.op, problem, so);
    const auto states = solver.solve(t);
    Eigen::MatrixXd C(ops.n_dofs(), static_cast<Eigen::Index>(t.size()));
    for (std::size_t k = 0; k < t.size(); ++k) C.col(static_cast<Eigen::Index>(k)) = states[k].concentration;
    return C;
  }
  physics::TransportProblem problem() const {
    physics::TransportProblem p;
    p.velocity_coefficients = box.reference_coefficients;
    p.diffusivity_m2_s = box.diffusivity_m2_s;
    return p;
  }
  Eigen::MatrixXd implant(double angle, double timescale, const std::vector<double>& t) const {
    physics::TransportProblem p = problem();
    p.releases = {physics::implant_release(*box.op, box_rod(angle), kSmoothing, kDose, timescale)};
    return solve(p, t);
  }
  Eigen::MatrixXd injection(const Eigen::Vector3d& x0, const std::vector<double>& t) const {
    physics::TransportProblem p = problem();
    p.initial_concentration = physics::injection_bolus(*box.op, x0, kRadius, kDose);
    return solve(p, t);
  }
  Eigen::MatrixXd lens(double tau, const std::vector<double>& t) const {
    physics::TransportProblem p = problem();
    p.releases = {physics::lens_release(*box.op, {box.mesh.boundary_tag("zmax")}, kDose, tau).source};
    return solve(p, t);
  }
  /// Full-order injections at the points, written as snapshot files injection_<k> and added to
  /// the store. Returns the number of files written.
  int add_injection_runs(rom::SnapshotStore& store, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<double>& t) const {
    int k = 0;
    for (const Eigen::Vector3d& x0 : points) {
      test::SyntheticRun run;
      run.route = "injection";
      run.location_m = x0;
      run.velocity_coefficients = box.reference_coefficients;
      run.diffusivity_m2_s = box.diffusivity_m2_s;
      store.add(test::write_snapshot_file(dir, "injection_" + std::to_string(k++), box.mesh, ops.mass, run, t,
                                          injection(x0, t)));
    }
    return k;
  }
  rom::RouteSources sources() const {
    rom::RouteSources s;
    s.injection_radius_m = kRadius;
    for (int a = -60; a <= 60; a += 10) s.implant_angles_deg.push_back(a);
    const physics::TransportOperator* op = box.op.get();
    s.implant_distribution = [op](double angle) {
      return physics::implant_release(*op, box_rod(angle), kSmoothing, 1.0, 1.0).distribution;
    };
    s.lens_distribution = physics::lens_release(*box.op, {box.mesh.boundary_tag("zmax")}, 1.0, 1.0).source.distribution;
    return s;
  }
  rom::TrainOptions train_options(double tol) const {
    rom::TrainOptions o;
    o.pod.energy_tolerance = tol;
    o.build.outputs = outputs;
    o.build.reference.form = rom::AdvectionForm::conservative;
    return o;
  }
};

const TrainingBox& training_box() {
  static const TrainingBox b;
  return b;
}

struct Comparison {
  rom::TrueError truth;
  rom::QueryResult result;
  double effectivity() const { return result.relative_field_error / truth.relative_field_error; }
};

Comparison compare(rom::RouteEvaluator& ev, rom::Query q, const Eigen::MatrixXd& full, const TrainingBox& b) {
  q.keep_states = true;
  Comparison c;
  c.result = ev.evaluate(q);
  c.truth = rom::true_error(ev.model(), c.result, full, b.ops.mass, q.dose, b.outputs);
  // without its states a query takes the field norm from the triangular factor of V_R
  // instead of forming a(t_n): the same norm and estimate to round-off
  q.keep_states = false;
  const rom::QueryResult lean = ev.evaluate(q);
  EXPECT_NEAR(lean.field_l2_norm, c.result.field_l2_norm, 1e-12 * c.result.field_l2_norm);
  EXPECT_NEAR(lean.relative_field_error, c.result.relative_field_error, 1e-12 * c.result.relative_field_error);
  EXPECT_EQ(lean.handover, c.result.handover);
  double max_ret_est = 0.0, max_cv_est = 0.0;
  for (std::size_t n = 0; n < c.result.times_s.size(); ++n) {
    max_ret_est = std::max(max_ret_est, c.result.retention_error[n]);
    if (!std::isnan(c.result.cv_error[n]))  // NaN where the CV is undefined; inf: the bound exceeds the mean
      max_cv_est = std::max(max_cv_est, c.result.cv_error[n]);
  }
  std::printf("  r = %d: true relative L2 %.3e, estimate %.3e, effectivity %.2f; retention error %.2e (est %.2e), "
              "CV error %.2e (est %.2e), mass balance %.1e, gamma %.3f s, cond(V) %.1e, %.3f ms\n",
              ev.model().rank(), c.truth.relative_field_error, c.result.relative_field_error, c.effectivity(),
              c.truth.max_retention_error, max_ret_est, c.truth.max_cv_error, max_cv_est, c.result.mass_balance_error,
              c.result.stability_s, c.result.eigenvector_condition, c.result.solve_s * 1e3);
  return c;
}

TEST(RomTrain, ImplantReproducesTrainingRunAndEstimateBoundsUnseenError) {
  const TrainingBox& b = training_box();
  const auto t = b.times(3.0, 30);
  rom::SnapshotStore store;
  for (double angle : {-50.0, 0.0, 50.0})
    for (double ts : {0.1, 1.0}) {
      test::SyntheticRun run;
      run.route = "implant";
      run.location_deg = angle;
      run.timescale_s = ts;
      run.velocity_coefficients = b.box.reference_coefficients;
      run.diffusivity_m2_s = b.box.diffusivity_m2_s;
      const std::string name = "implant_" + std::to_string(static_cast<int>(angle)) + "_" + std::to_string(ts);
      store.add(test::write_snapshot_file(b.dir, name, b.box.mesh, b.ops.mass, run, t, b.implant(angle, ts, t)));
    }
  const rom::RouteModel model = rom::train_route(store, rom::Route::implant, b.ops, b.sources(), b.train_options(1e-6));
  std::printf("implant ROM: rank %d (%d prescribed) from %d snapshots, sigma_1 %.3e, sigma_r/sigma_1 %.2e, "
              "interpolation error (dual, relative) %.3f, reduced %.2e, gamma %.3f s, estimator length %.3f\n",
              model.rank(), model.pod.n_prescribed, model.pod.n_snapshots, model.pod.singular_values(0),
              model.pod.singular_values(model.rank() - 2) / model.pod.singular_values(0),
              model.estimator.source_interpolation_relative, model.estimator.reduced_source_interpolation_relative,
              model.estimator.stability_s, model.estimator.inner_product_length_m);
  EXPECT_DOUBLE_EQ(model.trained.location_min_deg, -50.0);
  EXPECT_DOUBLE_EQ(model.trained.timescale_max_s, 1.0);
  rom::RouteEvaluator ev(model);
  rom::Query q;
  q.times_s = t;
  q.dose = kDose;
  // a training run: within the POD tolerance (energy 1e-6 ~ 1e-3 relative L2)
  q.location_deg = 0.0;
  q.timescale_s = 0.1;
  std::printf("implant, training run (0 deg, 0.1 s):\n");
  const Comparison train = compare(ev, q, store.run(2).concentration, b);
  EXPECT_LT(train.truth.relative_field_error, 5e-3);
  EXPECT_GE(train.effectivity(), 1.0);
  EXPECT_LT(train.result.mass_balance_error, 1e-10);
  for (const auto& w : train.result.warnings) EXPECT_EQ(w.find("mass balance"), std::string::npos) << w;
  {  // a model whose reduced source disagrees with its release (a file edited by hand): the query warns
    rom::RouteModel edited = model;
    edited.source_reduced *= 2.0;
    const rom::QueryResult r = rom::RouteEvaluator(edited).evaluate(q);
    EXPECT_GT(r.mass_balance_error, 0.1);
    bool warned = false;
    for (const auto& w : r.warnings) warned = warned || w.find("mass balance off by") != std::string::npos;
    EXPECT_TRUE(warned);
  }
  // unseen angle and timescale
  for (auto [angle, ts] : {std::pair{25.0, 0.3}, std::pair{-13.0, 2.0}, std::pair{44.0, 0.05}}) {
    q.location_deg = angle;
    q.timescale_s = ts;
    std::printf("implant, unseen (%.0f deg, %.2f s):\n", angle, ts);
    const Comparison c = compare(ev, q, b.implant(angle, ts, t), b);
    EXPECT_GE(c.effectivity(), 1.0);
    EXPECT_LT(c.truth.relative_field_error, 0.05);  // three training angles suffice with the source responses
    // outputs only: the same outputs and bounds, no field norm (Query::field)
    rom::Query qo = q;
    qo.field = false;
    const rom::QueryResult ro = ev.evaluate(qo);
    EXPECT_TRUE(std::isnan(ro.relative_field_error));
    ASSERT_EQ(ro.retention.size(), c.result.retention.size());
    for (std::size_t k = 0; k < ro.retention.size(); ++k) {
      EXPECT_EQ(ro.retention[k], c.result.retention[k]);
      EXPECT_EQ(ro.retention_error[k], c.result.retention_error[k]);
      if (std::isfinite(c.result.cv_error[k])) {
        EXPECT_EQ(ro.cv_error[k], c.result.cv_error[k]);
      }
    }
  }
  // leave-one-out effectivities and the calibration factor they suggest
  const rom::Calibration cal = rom::leave_one_out(store, rom::Route::implant, b.ops, b.sources(), b.train_options(1e-6));
  ASSERT_EQ(cal.effectivities.size(), 6u);
  for (std::size_t k = 0; k < cal.runs.size(); ++k) {
    const rom::SnapshotRun& r = store.run(cal.runs[k]);
    std::printf("leave-one-out (%.0f deg, %.1f s): true %.3e, estimate %.3e, effectivity %.2f\n", r.location_deg,
                r.timescale_s, cal.true_errors[k], cal.estimates[k], cal.effectivities[k]);
    EXPECT_GE(cal.effectivities[k], 1.0);
  }
  std::printf("leave-one-out calibration factor (min effectivity -> 1.5): %.3f\n", cal.factor);
  EXPECT_GT(cal.factor, 0.0);
}

TEST(RomTrain, InjectionAndLensEstimatesBoundUnseenErrors) {
  const TrainingBox& b = training_box();
  const auto t = b.times(2.0, 40);
  rom::SnapshotStore store;
  int k = b.add_injection_runs(store, {Eigen::Vector3d(0.3, 0.3, 0.5), Eigen::Vector3d(0.3, 0.7, 0.5),
                                       Eigen::Vector3d(0.5, 0.5, 0.3), Eigen::Vector3d(0.5, 0.5, 0.7)}, t);
  for (double tau : {0.2, 2.0}) {
    test::SyntheticRun run;
    run.route = "lens";
    run.timescale_s = tau;
    run.velocity_coefficients = b.box.reference_coefficients;
    run.diffusivity_m2_s = b.box.diffusivity_m2_s;
    store.add(test::write_snapshot_file(b.dir, "lens_" + std::to_string(k++), b.box.mesh, b.ops.mass, run, t,
                                        b.lens(tau, t)));
  }
  {
    const rom::RouteModel model = rom::train_route(store, rom::Route::injection, b.ops, b.sources(), b.train_options(1e-6));
    rom::RouteEvaluator ev(model, &b.mesh, &b.ops.mass);
    rom::Query q;
    q.times_s = t;
    q.location_m = Eigen::Vector3d(0.3, 0.7, 0.5);
    std::printf("injection, training point:\n");
    const Comparison train = compare(ev, q, store.run(1).concentration, b);
    EXPECT_LT(train.truth.relative_field_error, 5e-3);
    EXPECT_GE(train.effectivity(), 1.0);
    q.location_m = Eigen::Vector3d(0.4, 0.5, 0.5);
    std::printf("injection, unseen point (0.4, 0.5, 0.5):\n");
    const Comparison c = compare(ev, q, b.injection(q.location_m, t), b);
    EXPECT_GE(c.effectivity(), 1.0);
  }
  {
    const rom::RouteModel model = rom::train_route(store, rom::Route::lens, b.ops, b.sources(), b.train_options(1e-6));
    rom::RouteEvaluator ev(model);
    rom::Query q;
    q.times_s = t;
    for (double tau : {0.2, 0.7, 5.0}) {
      q.timescale_s = tau;
      std::printf("lens, tau %.2f s%s:\n", tau, tau == 0.2 ? " (training)" : "");
      const Comparison c = compare(ev, q, b.lens(tau, t), b);
      EXPECT_GE(c.effectivity(), 1.0);
      EXPECT_LT(c.truth.relative_field_error, 0.02);
      if (tau == 5.0) {
        EXPECT_FALSE(c.result.warnings.empty());  // outside the trained timescales
      }
    }
  }
}

}  // namespace
/// The early transients of boluses elsewhere (rom/offline/bolus_transients.hpp) prescribed to the
/// injection basis: an unseen point's field error falls, the estimate still bounds it.
TEST(RomTrain, InjectionTransientModesJoinTheBasisAndCutTheUnseenError) {
  const TrainingBox& b = training_box();
  const auto t = b.times(2.0, 40);
  rom::SnapshotStore store;
  b.add_injection_runs(store, {Eigen::Vector3d(0.3, 0.3, 0.5), Eigen::Vector3d(0.3, 0.7, 0.5),
                               Eigen::Vector3d(0.7, 0.5, 0.5)}, t);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(0.25, 0.75);
  Eigen::MatrixXd c0(b.ops.n_dofs(), 40);
  for (Eigen::Index j = 0; j < c0.cols(); ++j)
    c0.col(j) = physics::injection_bolus(*b.box.op, Eigen::Vector3d(u(gen), u(gen), u(gen)), kRadius, 1.0);
  const rom::ReferenceFlow flow{b.box.reference_coefficients, b.box.diffusivity_m2_s, rom::AdvectionForm::conservative};
  rom::BolusTransientOptions o;
  o.substeps = 8;
  o.save_every = 2;
  const Eigen::MatrixXd states = rom::bolus_transients(b.ops, flow, c0, t[1] - t[0], o);
  rom::PodOptions po;
  po.energy_tolerance = 1e-12;
  po.max_rank = 60;
  rom::RouteSources with = b.sources();
  with.injection_transient_modes = rom::pod(states, b.ops.mass, po).basis;
  const rom::RouteModel plain = rom::train_route(store, rom::Route::injection, b.ops, b.sources(), b.train_options(1e-6));
  const rom::RouteModel enriched = rom::train_route(store, rom::Route::injection, b.ops, with, b.train_options(1e-6));
  EXPECT_GT(enriched.rank(), plain.rank());
  // the modes lie in the basis: their M-projection error is round-off
  const Eigen::MatrixXd& Phi = enriched.basis;
  const Eigen::MatrixXd R = with.injection_transient_modes - Phi * (Phi.transpose() * (b.ops.mass * with.injection_transient_modes));
  EXPECT_LT(R.norm(), 1e-8 * with.injection_transient_modes.norm());
  // and the exact projection of c(t_1) from the adjoint of the basis coefficients (handover)
  rom::RouteModel handover = enriched;
  std::vector<rom::OutputFunctional> phi;
  for (int i = 0; i < handover.rank(); ++i)
    phi.push_back({"phi" + std::to_string(i), Eigen::VectorXd(b.ops.mass * handover.basis.col(i)), 1.0});
  rom::AdjointOptions ao;  // as train does: one Crank-Nicolson block over [0, t_1]
  ao.integrator = rom::AdjointOptions::Integrator::crank_nicolson;
  handover.injection->handover = rom::compute_output_adjoint(b.ops, flow, phi, {t[1]}, ao);
  rom::RouteEvaluator ev_plain(plain, &b.mesh, &b.ops.mass), ev_enriched(enriched, &b.mesh, &b.ops.mass),
      ev_handover(handover, &b.mesh, &b.ops.mass);
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.4, 0.5, 0.5), Eigen::Vector3d(0.6, 0.35, 0.45)}) {
    rom::Query q;
    q.times_s = t;
    q.location_m = x0;
    const Eigen::MatrixXd full = b.injection(x0, t);
    std::printf("injection at (%.2f, %.2f, %.2f) without / with %d transient modes:\n", x0.x(), x0.y(), x0.z(),
                static_cast<int>(with.injection_transient_modes.cols()));
    const Comparison a = compare(ev_plain, q, full, b);
    const Comparison c = compare(ev_enriched, q, full, b);
    EXPECT_LT(c.truth.relative_field_error, 0.25 * a.truth.relative_field_error);  // measured 0.08x, 0.12x
    // the field at t = 0 is the bolus itself (QueryResult::exact_initial), not its projection: on
    // the evaluator's core of 4.5 R, whose distance to the full bolus (~1e-8 here) is the estimate
    EXPECT_TRUE(c.result.exact_initial);
    EXPECT_LE(c.truth.field_error[0], c.result.field_error[0]);
    EXPECT_LE(c.result.field_error[0], 1e-7 * std::sqrt(full.col(0).dot(b.ops.mass * full.col(0))));
    const Comparison h = compare(ev_handover, q, full, b);
    ASSERT_TRUE(h.result.handover);
    EXPECT_FALSE(c.result.handover);
    EXPECT_LT(h.truth.relative_field_error, c.truth.relative_field_error);
    EXPECT_GE(h.effectivity(), 1.0);
    // a(t_1) is the M-projection of the full-order c(t_1): the error there is the best approximation's
    const Eigen::VectorXd c1 = full.col(1);
    const Eigen::VectorXd best = c1 - handover.basis * (handover.basis.transpose() * (b.ops.mass * c1));
    EXPECT_NEAR(h.truth.field_error[1], std::sqrt(best.dot(b.ops.mass * best)), 1e-6 * std::sqrt(c1.dot(b.ops.mass * c1)));
    EXPECT_GE(c.effectivity(), 1.0);
  }
}

}  // namespace aqueous
