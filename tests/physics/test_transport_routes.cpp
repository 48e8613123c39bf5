// Transport: the delivery routes on boxes — well-mixed limit of the
// injection, implant and lens releases integrating to the dose, positivity of
// the SUPG solution, bad input.
#include "aqueous/common/error.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/physics/transport.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "test_transport_utils.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace aqueous {
namespace {

using physics::AdvectionForm;
using test::TransportBox;

/// Uniform flow U along x through the unit cube: inflow xmin (drug-free), outlet xmax.
struct ThroughFlow {
  TransportBox box;
  Eigen::VectorXd u;
  ThroughFlow(int n, int degree, double speed) : box({0, 0, 0}, {1, 1, 1}, n, degree) {
    u = box.velocity([speed](const Eigen::Vector3d&) { return Eigen::Vector3d(speed, 0, 0); });
  }
  physics::TransportOperator make_operator(double reference_D, bool supg = true) const {
    physics::TransportDiscretisation opt;
    opt.outlet_tags = {box.mesh.boundary_tag("xmax")};
    opt.supg = supg;
    opt.reference_diffusivity_m2_s = reference_D;
    return physics::TransportOperator(*box.space, *box.velocity_space, {u}, opt);
  }
};

/// Large D: the chamber is well mixed, the outlet sees the mean concentration
/// and the injected drug leaves as exp(-Q t / V) (Q = U A = 1, V = 1).
TEST(TransportRoutes, WellMixedInjectionDecaysExponentially) {
  const ThroughFlow flow(4, 1, 1.0);
  const double D = 100.0;  // Pe = U L / D = 0.01
  const auto op = flow.make_operator(D);
  for (AdvectionForm form : {AdvectionForm::conservative, AdvectionForm::advective}) {
    physics::TransportProblem problem;
    problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
    problem.diffusivity_m2_s = D;
    problem.form = form;
    problem.initial_concentration = physics::injection_bolus(op, Eigen::Vector3d(0.4, 0.5, 0.5), 0.3, 1.0);
    physics::TransportSolver solver(op, problem);
    for (double t : {0.25, 0.5, 1.0, 2.0}) {
      const physics::TransportState s = solver.advance_to(t);
      const double expected = std::exp(-t);
      std::printf("well mixed (%s) t = %.2f V/Q: retention %.5f, exp(-Qt/V) %.5f, cleared %.5f\n",
                  form == AdvectionForm::conservative ? "conservative" : "advective", t, s.in_fluid, expected,
                  s.cleared);
      EXPECT_NEAR(s.in_fluid / expected, 1.0, 0.02);
      EXPECT_NEAR(s.in_fluid + s.cleared, 1.0, 1e-9);
    }
  }
}

/// Implant in a closed box: the released mass follows dose (1 - exp(-gamma t)) (eq. 5).
TEST(TransportRoutes, ImplantReleaseIntegratesToTheDose) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 8, 1);
  const Eigen::VectorXd u = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, 1.0); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = 0.01;
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u}, opt);
  physics::Rod rod;
  rod.centre_m = Eigen::Vector3d(0.5, 0.3, 0.5);
  rod.axis = Eigen::Vector3d(1, 1, 0).normalized();
  rod.length_m = 0.3;
  rod.diameter_m = 0.06;
  physics::check_rod_in_mesh(*box.space, rod, "implant.angle_deg");
  const double dose = 10e-9, timescale = 0.1;  // 10 ug
  const physics::ReleaseSource implant = physics::implant_release(op, rod, 0.02, dose, timescale);
  EXPECT_NEAR(implant.distribution.sum(), 1.0, 1e-12);
  physics::TransportProblem problem;
  problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
  problem.diffusivity_m2_s = 0.01;
  problem.releases = {implant};
  physics::TransportSolverOptions so;
  so.bdf.relative_tolerance = 1e-7;
  physics::TransportSolver solver(op, problem, so);
  for (double t : {0.02, 0.1, 0.3, 1.0, 2.0}) {
    const physics::TransportState s = solver.advance_to(t);
    const double released = dose * (1.0 - std::exp(-t / timescale));
    std::printf("implant t = %.0f tau: in fluid %.8f dose, analytic %.8f, in source %.3e dose\n", t / timescale,
                s.in_fluid / dose, released / dose, s.in_sources / dose);
    EXPECT_NEAR(s.in_fluid / dose, released / dose, 2e-6);
    EXPECT_NEAR(s.in_sources / dose, std::exp(-t / timescale), 2e-6);
    EXPECT_LT(s.mass_balance_error, 1e-10);
  }
  // the implant of a conforming mesh: a uniform density over its cells
  const physics::ReleaseSource cells = physics::region_release(op, {box.mesh.region_tag("domain")}, dose, timescale);
  EXPECT_NEAR(cells.distribution.sum(), 1.0, 1e-12);
  EXPECT_THROW(physics::implant_release(op, rod, 0.02, dose, -1.0), InputError);
  EXPECT_THROW(physics::implant_release(op, rod, 0.02, -dose, timescale), InputError);
  rod.centre_m = Eigen::Vector3d(0.95, 0.5, 0.5);  // sticks out of the box
  EXPECT_THROW(physics::check_rod_in_mesh(*box.space, rod, "implant.angle_deg"), InputError);
}

/// The implant's source is assembled only on the cells near the rod (physics::rod_support):
/// outside that ball the smoothed indicator is exactly 0.0, so the vector equals the one
/// assembled over every cell.
TEST(TransportRoutes, ImplantSourceOnTheCellsNearTheRodEqualsTheWholeMesh) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 10, 1);
  const Eigen::VectorXd u = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, 1.0); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = 1e-4;  // SUPG active: its part of the load is restricted too
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u}, opt);
  physics::Rod rod;
  rod.centre_m = Eigen::Vector3d(0.4, 0.45, 0.5);
  rod.axis = Eigen::Vector3d(1, 1, 0).normalized();
  rod.length_m = 0.2;
  rod.diameter_m = 0.04;
  const double smoothing = 0.004;
  const fem::ScalarFunction chi = physics::rod_indicator(rod, smoothing);
  // beyond the support ball the indicator is exactly zero (and already at 19.5 widths)
  const Eigen::Vector3d side(0.0, 0.0, 1.0);  // normal to the axis
  for (double widths : {19.5, physics::kRodZeroWidths})
    EXPECT_EQ(chi(rod.centre_m + (0.5 * rod.diameter_m + widths * smoothing) * side), 0.0) << widths;
  EXPECT_GT(chi(rod.centre_m + (0.5 * rod.diameter_m + 15.0 * smoothing) * side), 0.0);
  const fem::SupportBall ball = physics::rod_support(rod, smoothing);
  EXPECT_LT(ball.radius_m, 0.25);  // a small part of the box
  const Eigen::VectorXd near = physics::implant_release(op, rod, smoothing, 1.0, 1.0).distribution;
  const Eigen::VectorXd all = physics::release_distribution(op, chi);
  std::printf("implant source near the rod vs whole mesh: max difference %.3e (max entry %.3e)\n",
              (near - all).cwiseAbs().maxCoeff(), all.cwiseAbs().maxCoeff());
  EXPECT_LE((near - all).cwiseAbs().maxCoeff(), 1e-14 * all.cwiseAbs().maxCoeff());
  EXPECT_GT(all.cwiseAbs().maxCoeff(), 0.0);
}

/// Lens: J(t) = J0 exp(-t/tau) on one face with J0 = M / (A tau) (eqs. 6-7);
/// in a closed box all of it stays: int c = M (1 - exp(-t/tau)).
TEST(TransportRoutes, LensFluxIntegratesToTheDose) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 6, 2);
  const Eigen::VectorXd u = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, 0.5); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = 0.01;
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u}, opt);
  const double dose = 1e-8, tau = 2.0;
  const physics::LensRelease lens = physics::lens_release(op, {box.mesh.boundary_tag("zmax")}, dose, tau);
  EXPECT_NEAR(lens.area_m2, 1.0, 1e-12);
  EXPECT_NEAR(lens.initial_flux * lens.area_m2 * tau / dose, 1.0, 1e-12);  // eq. (7)
  EXPECT_NEAR(lens.source.distribution.sum(), 1.0, 1e-12);
  physics::TransportProblem problem;
  problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
  problem.diffusivity_m2_s = 0.01;
  problem.releases = {lens.source};
  physics::TransportSolverOptions so;
  so.bdf.relative_tolerance = 1e-7;
  physics::TransportSolver solver(op, problem, so);
  for (double t : {0.5, 2.0, 10.0, 30.0}) {
    const physics::TransportState s = solver.advance_to(t);
    std::printf("lens t = %.2f tau: in fluid %.8f dose, analytic %.8f\n", t / tau, s.in_fluid / dose,
                1.0 - std::exp(-t / tau));
    EXPECT_NEAR(s.in_fluid / dose, 1.0 - std::exp(-t / tau), 2e-6);
  }
  EXPECT_THROW(physics::lens_release(op, {box.mesh.boundary_tag("zmax")}, dose, 0.0), InputError);
}

/// Advection-dominated transport of an injected bolus (cell Peclet ~ 40):
/// SUPG keeps the undershoot small; plain Galerkin oscillates.
/// Advection-dominated transport of an injected bolus (cell Peclet ~ 40, bolus
/// radius 2.4 h): SUPG keeps the undershoot small, plain Galerkin oscillates
/// more (the worst dip is at the first output). Row-sum mass lumping was tried
/// and is worse (-12 % with SUPG): the consistent mass stays.
TEST(TransportRoutes, SupgStaysNearlyPositive) {
  const ThroughFlow flow(12, 1, 1.0);
  const double D = 1e-3;
  struct Variant {
    const char* name;
    bool supg;
    double worst_first = 0.0, worst_later = 0.0, peak = 0.0;
  };
  Variant variants[] = {{"SUPG", true}, {"Galerkin", false}};
  for (Variant& v : variants) {
    const auto op = flow.make_operator(D, v.supg);
    physics::TransportProblem problem;
    problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
    problem.diffusivity_m2_s = D;
    problem.initial_concentration = physics::injection_bolus(op, Eigen::Vector3d(0.25, 0.5, 0.5), 0.2, 1.0);
    const double c0_max = problem.initial_concentration.maxCoeff();
    physics::TransportSolver solver(op, problem);
    if (v.supg) std::printf("positivity: cell Peclet max %.1f\n", op.peclet(Eigen::VectorXd::Ones(1), D).max);
    for (int k = 1; k <= 10; ++k) {
      const physics::TransportState s = solver.advance_to(0.06 * k);
      const double ratio = s.concentration.minCoeff() / s.concentration.maxCoeff();
      (k == 1 ? v.worst_first : v.worst_later) = std::min(k == 1 ? v.worst_first : v.worst_later, ratio);
      if (k == 10) v.peak = s.concentration.maxCoeff() / c0_max;
    }
    const auto st = solver.stats();
    std::printf("positivity (%s): min c / max c = %.4f at t = 0.06, %.4f later; peak at t = 0.6: %.3f of c0 max; "
                "steps %ld\n",
                v.name, v.worst_first, v.worst_later, v.peak, st.bdf.steps);
  }
  EXPECT_GT(variants[0].worst_first, -0.05);
  EXPECT_GT(variants[0].worst_later, -0.03);
  EXPECT_LT(variants[1].worst_first, variants[0].worst_first);  // SUPG helps
  EXPECT_LT(variants[1].worst_later, variants[0].worst_later);
}

TEST(TransportRoutes, InjectionBadInput) {
  const ThroughFlow flow(3, 1, 1.0);
  const auto op = flow.make_operator(1.0);
  EXPECT_THROW(physics::injection_bolus(op, Eigen::Vector3d(1.5, 0.5, 0.5), 0.1, 1.0), InputError);
  EXPECT_THROW(physics::injection_bolus(op, Eigen::Vector3d(0.5, 0.5, 0.5), -0.1, 1.0), InputError);
  EXPECT_THROW(physics::injection_bolus(op, Eigen::Vector3d(0.5, 0.5, 0.5), 0.1, -1.0), InputError);
  EXPECT_THROW(physics::injection_bolus(op, Eigen::Vector3d(0.5, 0.5, 0.5), 1e-4, 1.0), InputError);  // unresolved
  const Eigen::VectorXd c = physics::injection_bolus(op, Eigen::Vector3d(0.5, 0.5, 0.5), 0.3, 2.0);
  EXPECT_NEAR(op.integral(c), 2.0, 1e-13);
  EXPECT_GE(c.minCoeff(), 0.0);
  physics::TransportProblem problem;
  problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
  problem.diffusivity_m2_s = -1.0;
  problem.initial_concentration = c;
  EXPECT_THROW(physics::TransportSolver(op, problem), InputError);
}

}  // namespace
}  // namespace aqueous

namespace aqueous {

// The bolus must fit in the anterior chamber: a slab 0 < z < 2 mm (region 1) over another
// region (2) for z < 0, nothing above 2 mm; bolus radius 0.5 mm.
TEST(InjectionPoint, TheBolusMustFitInTheChamber) {
  const auto region_at = [](const Eigen::Vector3d& x) {
    if (std::abs(x.x()) > 5e-3 || std::abs(x.y()) > 5e-3 || x.z() > 2e-3 || x.z() < -1e-3) return -1;
    return x.z() > 0 ? 1 : 2;
  };
  const auto message = [&](double z_mm) {
    try {
      physics::check_injection_point(region_at, 1, Eigen::Vector3d(0, 0, z_mm * 1e-3), 0.5e-3, "0,0,z");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(1.0), "");   // 0.5 mm clear of both walls
  EXPECT_EQ(message(0.51), "");  // just clear of the floor
  EXPECT_NE(message(0.49).find("reaches out of the anterior chamber towards -z"), std::string::npos) << message(0.49);
  EXPECT_NE(message(0.02).find("towards -z"), std::string::npos) << message(0.02);    // on the floor (the iris)
  EXPECT_NE(message(1.8).find("towards +z"), std::string::npos) << message(1.8);      // near the roof (the cornea)
  EXPECT_NE(message(-0.2).find("not in the anterior chamber"), std::string::npos);  // the other region
  EXPECT_NE(message(3.0).find("outside the fluid"), std::string::npos);
  EXPECT_NE(message(0.49).find("transport.injection_radius_mm"), std::string::npos);
}

}  // namespace aqueous
