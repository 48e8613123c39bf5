// Output adjoint of the injection route (rom/output_adjoint.hpp): with a poor
// field basis (random, r = 6) the injection outputs still equal the full order's
// at any injection point, because they come from the adjoint states; with a
// coarse SVD tolerance the stored truncation bound still bounds the true error.
#include "aqueous/common/error.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/output_adjoint.hpp"
#include "aqueous/rom/offline/pod.hpp"
#include "aqueous/rom/offline/route_training.hpp"
#include "aqueous/rom/offline/transport_adapter.hpp"
#include "rom_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace aqueous {
namespace {

constexpr double kRadius = 0.15, kDose = 2.0;

/// q1..q4: the quarters x < 1/2 / y < 1/2 of the unit cube, w = M chi (vertex indicator)
std::vector<rom::OutputFunctional> quarters(const mesh::Mesh& mesh, const rom::SparseMatrix& M) {
  std::vector<rom::OutputFunctional> out;
  for (int q = 0; q < 4; ++q) {
    Eigen::VectorXd chi = Eigen::VectorXd::Zero(M.rows());
    for (int v = 0; v < mesh.n_vertices(); ++v) {
      const Eigen::Vector3d& x = mesh.vertices[static_cast<std::size_t>(v)];
      const int iq = (x.x() < 0.5 ? 0 : 1) + (x.y() < 0.5 ? 0 : 2);
      if (iq == q) chi(v) = 1.0;
    }
    const Eigen::VectorXd w = M * chi;
    out.push_back({"q" + std::to_string(q + 1), w, w.sum()});
  }
  return out;
}

struct BoxInjection {
  test::BoxTransport box{6, 1.0, 0.7, 0.02};
  rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  rom::MeshData mesh = rom::mesh_data(box.mesh);
  std::vector<rom::OutputFunctional> outputs = quarters(box.mesh, ops.mass);
  std::vector<double> times = {0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0};
  rom::ReferenceFlow flow{box.reference_coefficients, box.diffusivity_m2_s, rom::AdvectionForm::conservative};

  std::vector<rom::OutputFunctional> functionals() const {
    std::vector<rom::OutputFunctional> f;
    const Eigen::VectorXd fluid = ops.mass * Eigen::VectorXd::Ones(ops.n_dofs());
    f.push_back({"fluid", fluid, fluid.sum()});
    for (const auto& o : outputs) f.push_back(o);
    return f;
  }
  /// the injection route model on a given basis (outputs q1..q4)
  rom::RouteModel model(const Eigen::MatrixXd& basis) const {
    rom::BuildOptions build;
    build.reference = flow;
    build.outputs = outputs;
    rom::RouteSources src;
    src.injection_radius_m = kRadius;
    return rom::build_route_model(rom::Route::injection, basis, ops, src, build);
  }
  /// full-order states of an injection at x0 (tight tolerances)
  Eigen::MatrixXd full_order(const Eigen::Vector3d& x0) const {
    physics::TransportProblem problem;
    problem.velocity_coefficients = box.reference_coefficients;
    problem.diffusivity_m2_s = box.diffusivity_m2_s;
    problem.initial_concentration = physics::injection_bolus(*box.op, x0, kRadius, kDose);
    physics::TransportSolverOptions so;
    so.bdf.relative_tolerance = 1e-10;
    so.absolute_tolerance = 1e-13;
    so.bdf.stop_at_outputs = true;
    physics::TransportSolver solver(*box.op, problem, so);
    const std::vector<physics::TransportState> states = solver.solve(times);
    Eigen::MatrixXd full(ops.n_dofs(), static_cast<Eigen::Index>(times.size()));
    for (std::size_t k = 0; k < states.size(); ++k) full.col(static_cast<Eigen::Index>(k)) = states[k].concentration;
    return full;
  }
};

TEST(RomOutputAdjoint, InjectionOutputsEqualTheFullOrderWithAPoorFieldBasis) {
  const BoxInjection s;
  std::mt19937 gen(3);
  std::normal_distribution<double> g;
  Eigen::MatrixXd Phi(s.ops.n_dofs(), 6);
  for (Eigen::Index i = 0; i < Phi.size(); ++i) Phi.data()[i] = g(gen);
  rom::m_orthonormalise(Phi, s.ops.mass);
  rom::RouteModel model = s.model(Phi);
  rom::AdjointOptions ao;
  ao.relative_tolerance = 1e-10;
  ao.svd_tolerance = 1e-14;
  model.injection->dual = rom::compute_output_adjoint(s.ops, s.flow, s.functionals(), s.times, ao);
  rom::RouteEvaluator ev(model, &s.mesh, &s.ops.mass);
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.3, 0.41, 0.52), Eigen::Vector3d(0.72, 0.2, 0.35)}) {
    rom::Query q;
    q.dose = kDose;
    q.times_s = s.times;
    q.location_m = x0;
    q.keep_states = true;
    const rom::QueryResult res = ev.evaluate(q);
    ASSERT_TRUE(res.adjoint_outputs);
    // the outputs-only query (no trajectory) gives the same outputs and bounds, no field estimate
    rom::Query qo = q;
    qo.field = false;
    qo.keep_states = false;
    const rom::QueryResult ro = ev.evaluate(qo);
    ASSERT_TRUE(ro.adjoint_outputs);
    EXPECT_TRUE(std::isnan(ro.relative_field_error));
    EXPECT_EQ(ro.states.size(), 0);
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      EXPECT_EQ(ro.retention[k], res.retention[k]);
      EXPECT_NEAR(ro.cleared[k], res.cleared[k], 1e-13 * kDose);
      EXPECT_EQ(ro.retention_error[k], res.retention_error[k]);
      if (std::isfinite(res.cv[k])) {
        EXPECT_EQ(ro.cv[k], res.cv[k]);
      }
      if (std::isfinite(res.cv_error[k])) {
        EXPECT_EQ(ro.cv_error[k], res.cv_error[k]);
      }
      for (std::size_t j = 0; j < s.outputs.size(); ++j) {
        EXPECT_EQ(ro.outputs[j].mean[k], res.outputs[j].mean[k]);
        EXPECT_EQ(ro.outputs[j].mean_error[k], res.outputs[j].mean_error[k]);
      }
    }
    const Eigen::MatrixXd full = s.full_order(x0);
    double retention_error = 0.0, mean_error = 0.0, cv_error = 0.0, bound = 0.0;
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      const Eigen::VectorXd c = full.col(static_cast<Eigen::Index>(k));
      retention_error = std::max(retention_error, std::abs(res.retention[k] - s.functionals()[0].weights.dot(c) / kDose));
      std::vector<double> means;
      for (std::size_t j = 0; j < s.outputs.size(); ++j) {
        const double mean = s.outputs[j].weights.dot(c) / s.outputs[j].volume_m3;
        means.push_back(mean);
        mean_error = std::max(mean_error, std::abs(res.outputs[j].mean[k] - mean) / (kDose / s.outputs[j].volume_m3));
      }
      // CV = std / mean: its error grows as 1/retention once the drug has left (the box flushes in ~1)
      if (res.retention[k] > 0.05) cv_error = std::max(cv_error, std::abs(res.cv[k] - rom::coefficient_of_variation(means)));
      bound = std::max(bound, res.retention_error[k]);
    }
    const rom::TrueError te = rom::true_error(model, res, full, s.ops.mass, kDose);
    std::printf("adjoint outputs at (%.2f, %.2f, %.2f), rank %d: max retention error %.1e, max quarter-mean error %.1e "
                "(of dose/volume), max CV error %.1e (retention > 0.05; final retention %.1e), retention bound %.1e; field error of the r = 6 basis %.2f\n",
                x0.x(), x0.y(), x0.z(), model.injection->dual.rank(), retention_error, mean_error, cv_error, res.retention.back(), bound,
                te.relative_field_error);
    EXPECT_LT(retention_error, 1e-7);
    EXPECT_LT(mean_error, 1e-7);
    EXPECT_LT(cv_error, 1e-6);
    EXPECT_GT(te.relative_field_error, 0.1);  // the basis is poor: the outputs did not come from it
  }
}

TEST(RomOutputAdjoint, TruncationBoundHoldsAtACoarseSvdTolerance) {
  const BoxInjection s;
  const std::vector<rom::OutputFunctional> f = s.functionals();
  rom::AdjointOptions exact, coarse;
  exact.relative_tolerance = coarse.relative_tolerance = 1e-10;
  exact.svd_tolerance = 1e-15;
  coarse.svd_tolerance = 1e-3;
  const rom::OutputAdjoint a = rom::compute_output_adjoint(s.ops, s.flow, f, s.times, exact);
  const rom::OutputAdjoint b = rom::compute_output_adjoint(s.ops, s.flow, f, s.times, coarse);
  ASSERT_LT(b.rank(), a.rank());
  const rom::InjectionProjector proj(s.mesh, s.ops.mass, Eigen::MatrixXd::Zero(s.ops.n_dofs(), 1), kRadius);
  int tight = 0;
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.2, 0.3, 0.5), Eigen::Vector3d(0.5, 0.5, 0.5),
                                    Eigen::Vector3d(0.8, 0.7, 0.25)}) {
    const rom::InjectionProjector::Result ic = proj.project(x0, kDose);
    const rom::AdjointOutputs ya = rom::evaluate_output_adjoint(a, ic.dofs, ic.values);
    const rom::AdjointOutputs yb = rom::evaluate_output_adjoint(b, ic.dofs, ic.values);
    double worst_ratio = 0.0;
    for (Eigen::Index i = 0; i < ya.value.size(); ++i) {
      const double err = std::abs(yb.value(i) - ya.value(i));
      EXPECT_LE(err, yb.bound(i) * (1.0 + 1e-9) + ya.bound(i) + 1e-12 * kDose) << "entry " << i;
      worst_ratio = std::max(worst_ratio, err / std::max(yb.bound(i), 1e-300));
    }
    std::printf("coarse adjoint (rank %d of %d): max |error| / bound = %.2f\n", b.rank(), a.rank(), worst_ratio);
    if (worst_ratio > 1e-3) ++tight;
  }
  EXPECT_GT(tight, 0);  // the bound is not vacuous: the truncation error is visible
}

/// Basis from the full-order trajectories of injections at other points (plus the constant).
TEST(RomInjectionEnrichment, EnrichedFieldIsFarCloserAndTheEstimateBoundsIt) {
  const BoxInjection s;
  const int n = s.ops.n_dofs();
  std::vector<Eigen::Vector3d> train = {Eigen::Vector3d(0.25, 0.3, 0.4), Eigen::Vector3d(0.7, 0.6, 0.6),
                                        Eigen::Vector3d(0.4, 0.75, 0.3)};
  Eigen::MatrixXd snaps(n, 1 + static_cast<Eigen::Index>(train.size() * (s.times.size() - 1)));
  snaps.col(0).setOnes();
  Eigen::Index col = 1;
  for (const Eigen::Vector3d& x : train) {
    const Eigen::MatrixXd f = s.full_order(x);
    for (Eigen::Index k = 1; k < f.cols(); ++k) snaps.col(col++) = f.col(k);  // t > 0 only: c0 is not in the basis
  }
  rom::m_orthonormalise(snaps, s.ops.mass, 1e-6);
  const rom::RouteModel plain = s.model(snaps);
  rom::RouteModel enriched = plain;
  enriched.injection->enrichment = rom::make_injection_enrichment(s.ops, s.flow);
  rom::RouteEvaluator ev_plain(plain, &s.mesh, &s.ops.mass), ev_enriched(enriched, &s.mesh, &s.ops.mass);
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.5, 0.45, 0.5), Eigen::Vector3d(0.3, 0.6, 0.65)})
   for (int k : {1, 3}) {
    rom::Query q;
    q.enrichment_vectors = k;
    q.dose = kDose;
    q.times_s = s.times;
    q.location_m = x0;
    q.keep_states = true;
    q.enrich_field = true;
    const rom::QueryResult a = ev_plain.evaluate(q), b = ev_enriched.evaluate(q);
    ASSERT_EQ(a.warnings.size(), 1u);  // requested on a model without the data: said, plain field
    EXPECT_NE(a.warnings[0].find("no enrichment data"), std::string::npos);
    rom::Query off = q;
    off.enrich_field = false;
    EXPECT_FALSE(ev_enriched.evaluate(off).enriched);
    ASSERT_FALSE(a.enriched);
    ASSERT_TRUE(b.enriched);
    const Eigen::MatrixXd full = s.full_order(x0);
    const rom::TrueError ta = rom::true_error(plain, a, full, s.ops.mass, kDose);
    const rom::TrueError tb = rom::true_error(enriched, b, full, s.ops.mass, kDose);
    double worst = 0.0;  // max_n true / estimated error at each time
    for (std::size_t k = 0; k < s.times.size(); ++k)
      if (tb.field_error[k] > 1e-8 * tb.field_l2_norm) worst = std::max(worst, tb.field_error[k] / b.field_error[k]);
    std::printf("injection at (%.2f, %.2f, %.2f), k = %d, rank %d: relative L2 error plain %.3f (estimate %.2f), enriched %.4f "
                "(estimate %.3f, effectivity %.2f; max_n true/estimate %.2f), %.3f ms\n",
                x0.x(), x0.y(), x0.z(), k, plain.rank(), ta.relative_field_error, a.relative_field_error,
                tb.relative_field_error, b.relative_field_error, b.relative_field_error / tb.relative_field_error, worst,
                b.solve_s * 1e3);
    EXPECT_LT(tb.relative_field_error, 0.7 * ta.relative_field_error);  // measured 0.47x and 0.65x
    // c0 (on the evaluator's core of 4.5 R) is in the enriched space: what is left at t = 0 is the
    // core's distance to the full bolus, which the estimate holds
    EXPECT_LE(tb.field_error[0], 1e-7 * std::sqrt(full.col(0).dot(s.ops.mass * full.col(0))));
    EXPECT_LE(tb.field_error[0], b.field_error[0]);
    EXPECT_GE(b.relative_field_error, tb.relative_field_error);  // the estimate is above the true error
    EXPECT_LE(worst, 1.0);                                       // at every output time
    // the enriched field's mass equals the adjoint's (exact) fluid mass to the field error
    const Eigen::MatrixXd c = ev_enriched.reconstruct(b);
    const Eigen::VectorXd one_m = s.ops.mass * Eigen::VectorXd::Ones(n);
    EXPECT_NEAR(one_m.dot(c.col(0)), kDose, 1e-10 * kDose);
  }
}

TEST(RomOutputAdjoint, CrankNicolsonBlockMatchesCvodeWithSecondOrder) {
  // the handover's integrator (rom_training.cpp): all functionals as one block, fixed steps
  const BoxInjection s;
  const std::vector<rom::OutputFunctional> f = s.functionals();
  rom::AdjointOptions bdf, cn16, cn32;
  bdf.relative_tolerance = 1e-11;
  bdf.absolute_tolerance = 1e-14;
  bdf.svd_tolerance = cn16.svd_tolerance = cn32.svd_tolerance = 1e-15;
  cn16.integrator = cn32.integrator = rom::AdjointOptions::Integrator::crank_nicolson;
  cn16.substeps = 16;
  cn32.substeps = 32;
  const rom::OutputAdjoint a = rom::compute_output_adjoint(s.ops, s.flow, f, s.times, bdf);
  const rom::OutputAdjoint b16 = rom::compute_output_adjoint(s.ops, s.flow, f, s.times, cn16);
  const rom::OutputAdjoint b32 = rom::compute_output_adjoint(s.ops, s.flow, f, s.times, cn32);
  EXPECT_EQ(b32.crank_nicolson_substeps, 32);
  EXPECT_EQ(a.crank_nicolson_substeps, 0);
  const rom::InjectionProjector proj(s.mesh, s.ops.mass, Eigen::MatrixXd::Zero(s.ops.n_dofs(), 1), kRadius);
  const rom::InjectionProjector::Result ic = proj.project(Eigen::Vector3d(0.3, 0.6, 0.45), kDose);
  const Eigen::MatrixXd y = rom::evaluate_output_adjoint(a, ic.dofs, ic.values).value;
  const Eigen::MatrixXd e16 = rom::evaluate_output_adjoint(b16, ic.dofs, ic.values).value - y;
  const Eigen::MatrixXd e32 = rom::evaluate_output_adjoint(b32, ic.dofs, ic.values).value - y;
  const double scale = y.cwiseAbs().maxCoeff();
  const double order = std::log2(e16.cwiseAbs().maxCoeff() / e32.cwiseAbs().maxCoeff());
  std::printf("CN block adjoint vs CVODE (rtol 1e-11): max error / max output %.2e (16 substeps), %.2e (32), order %.2f\n",
              e16.cwiseAbs().maxCoeff() / scale, e32.cwiseAbs().maxCoeff() / scale, order);
  EXPECT_LT(e32.col(0).cwiseAbs().maxCoeff(), 1e-12 * scale);  // t = 0 has no time error
  EXPECT_LT(e32.cwiseAbs().maxCoeff(), 1e-3 * scale);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.3);
  cn16.smoothing_half_steps = 3;
  EXPECT_THROW(rom::compute_output_adjoint(s.ops, s.flow, f, s.times, cn16), InputError);
}

TEST(RomOutputAdjoint, RefusesBadInput) {
  const BoxInjection s;
  std::vector<rom::OutputFunctional> f = s.functionals();
  EXPECT_THROW(rom::compute_output_adjoint(s.ops, s.flow, {}, s.times), InputError);
  EXPECT_THROW(rom::compute_output_adjoint(s.ops, s.flow, f, {0.0, 1.0, 1.0}), InputError);
  f[1].volume_m3 = 0.0;
  EXPECT_THROW(rom::compute_output_adjoint(s.ops, s.flow, f, s.times), InputError);
}

}  // namespace
}  // namespace aqueous
