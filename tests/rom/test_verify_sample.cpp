// The samples of `aqueous verify` (rom/offline/verification.hpp verify_sample): every
// injection point drawn is one the full order takes, i.e. the bolus is clear of the chamber's
// walls (physics::check_injection_point), also where the training box reaches the walls.
#include "aqueous/common/error.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/offline/verification.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace aqueous::rom {
namespace {

TEST(RomVerifySample, InjectionPointsKeepTheBolusInsideTheChamber) {
  // a 2 mm cube that is all anterior chamber, trained over the whole of it
  mesh::Mesh box = mesh::box_mesh({0, 0, 0}, {2e-3, 2e-3, 2e-3}, 6, 6, 6);
  box.regions = {{"anterior_chamber", 7}};
  box.cell_region.assign(box.cells.size(), 7);
  const fem::PointLocator locator(box);
  RouteModel m;
  m.route = Route::injection;
  m.trained.location_min_m = Eigen::Vector3d::Zero();
  m.trained.location_max_m = Eigen::Vector3d::Constant(2e-3);
  const double radius = 0.3e-3;
  const auto region_at = [&](const Eigen::Vector3d& x) { return locator.region_at(x); };
  // the raw draws of the training box: many put the bolus across a wall, which the full order refuses
  std::mt19937_64 raw(5);
  int refused = 0;
  for (int k = 0; k < 200; ++k) {
    const eye::TransportRequest r = random_trained_request("injection", m, raw);
    try {
      physics::check_injection_point(region_at, 7, scenario::parse_point_mm(r.location, "--location"), radius, r.location);
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 50);
  std::mt19937_64 rng(5);
  for (int k = 0; k < 200; ++k) {
    const eye::TransportRequest r = verify_sample("injection", m, locator, radius, rng);
    const Eigen::Vector3d x = scenario::parse_point_mm(r.location, "--location");
    EXPECT_NO_THROW(physics::check_injection_point(region_at, 7, x, radius, r.location)) << r.location;
    EXPECT_TRUE(((x.array() >= radius - 1e-7) && (x.array() <= 2e-3 - radius + 1e-7)).all()) << r.location;
  }
  // a bolus wider than the chamber: no point fits, one clear error
  try {
    verify_sample("injection", m, locator, 1.5e-3, rng);
    ADD_FAILURE() << "a bolus wider than the chamber was placed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no sample point found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aqueous::rom
