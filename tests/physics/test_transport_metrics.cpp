// Output functionals of transport runs (physics/transport_metrics.hpp): quadrant
// volumes, means and CV against exact values on a box whose mesh conforms to the
// split planes x = 0 and y = 0.
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/transport_metrics.hpp"
#include "test_transport_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace aqueous {
namespace {

struct Box {
  test::TransportBox box{{-1, -1, 0}, {1, 1, 1}, 4, 1};
  std::unique_ptr<physics::TransportOperator> op;
  Box() {
    physics::TransportDiscretisation d;
    d.supg = false;
    op = std::make_unique<physics::TransportOperator>(*box.space, *box.velocity_space,
                                                      std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(3 * box.velocity_space->n_dofs())}, d);
  }
  Eigen::VectorXd interpolate(const std::function<double(const Eigen::Vector3d&)>& f) const {
    Eigen::VectorXd c(op->n_dofs());
    for (int i = 0; i < op->n_dofs(); ++i) c(i) = f(box.space->dof_coordinates()[i]);
    return c;
  }
};

TEST(TransportMetrics, QuadrantsOfALinearField) {
  const Box b;
  const int tag = b.box.mesh.cell_region.front();
  const physics::OutputFunctionals w = physics::output_functionals(*b.op, {tag});
  EXPECT_NEAR(w.ac_volume_m3, 4.0, 1e-12);
  for (double v : w.quadrant_volume_m3) EXPECT_NEAR(v, 1.0, 1e-12);
  // uniform c: every mean equals c, CV = 0
  const auto uniform = physics::evaluate_outputs(w, Eigen::VectorXd::Constant(b.op->n_dofs(), 3.0));
  for (double m : uniform.quadrant_mean) EXPECT_NEAR(m, 3.0, 1e-12);
  EXPECT_NEAR(uniform.cv, 0.0, 1e-12);
  EXPECT_NEAR(uniform.in_fluid, 12.0, 1e-12);
  // c = 2 + x: superior (x > 0) quadrants 2.5, inferior 1.5; CV = 0.5 / 2
  const auto lin = physics::evaluate_outputs(w, b.interpolate([](const Eigen::Vector3d& x) { return 2.0 + x.x(); }));
  EXPECT_NEAR(lin.quadrant_mean[0], 2.5, 1e-12);  // superior-nasal
  EXPECT_NEAR(lin.quadrant_mean[1], 2.5, 1e-12);  // superior-temporal
  EXPECT_NEAR(lin.quadrant_mean[2], 1.5, 1e-12);  // inferior-temporal
  EXPECT_NEAR(lin.quadrant_mean[3], 1.5, 1e-12);  // inferior-nasal
  EXPECT_NEAR(lin.cv, 0.25, 1e-12);
  EXPECT_NEAR(lin.ac_mean, 2.0, 1e-12);
  // c = 2 + y separates nasal (y > 0) from temporal
  const auto nasal = physics::evaluate_outputs(w, b.interpolate([](const Eigen::Vector3d& x) { return 2.0 + x.y(); }));
  EXPECT_NEAR(nasal.quadrant_mean[0], 2.5, 1e-12);
  EXPECT_NEAR(nasal.quadrant_mean[1], 1.5, 1e-12);
  // the planes rotated by 90 degrees: x' = y, y' = -x, so quadrant 1 (x' > 0, y' > 0) is y > 0, x < 0
  const physics::OutputFunctionals r = physics::output_functionals(*b.op, {tag}, std::numbers::pi / 2);
  const auto rot = physics::evaluate_outputs(r, b.interpolate([](const Eigen::Vector3d& x) { return 2.0 + x.x(); }));
  EXPECT_NEAR(rot.quadrant_mean[0], 1.5, 1e-12);
  EXPECT_NEAR(rot.quadrant_mean[1], 2.5, 1e-12);
  EXPECT_NEAR(rot.cv, 0.25, 1e-12);
}

TEST(TransportMetrics, CvOfOneLoadedQuadrant) {
  EXPECT_NEAR(physics::quadrant_cv({1.0, 0.0, 0.0, 0.0}), std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(physics::quadrant_cv({1.0, 1.0, 0.0, 0.0}), 1.0, 1e-14);
  EXPECT_EQ(physics::quadrant_cv({0.0, 0.0, 0.0, 0.0}), 0.0);
}

}  // namespace
}  // namespace aqueous
