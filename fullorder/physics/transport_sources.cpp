// Sources of the three delivery routes (see transport_sources.hpp).
#include "aqueous/physics/transport_sources.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/mesh/anterior_segment_geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace aqueous::physics {
namespace {

void require_positive(double value, const std::string& what) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw InputError(what + " must be a positive number, got " + std::to_string(value));
}

std::string point_mm(const Eigen::Vector3d& x_m) {
  std::ostringstream s;
  s.precision(4);
  s << x_m.x() * 1e3 << "," << x_m.y() * 1e3 << "," << x_m.z() * 1e3;
  return s.str();
}

/// Two unit vectors orthogonal to a and to each other.
std::pair<Eigen::Vector3d, Eigen::Vector3d> orthonormal_frame(const Eigen::Vector3d& a) {
  const Eigen::Vector3d trial = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = a.cross(trial).normalized();
  return {e1, a.cross(e1)};
}

}  // namespace

Eigen::VectorXd injection_bolus(const TransportOperator& op, const Eigen::Vector3d& centre_m, double radius_m,
                                double dose, const std::vector<int>& region_tags) {
  require_positive(radius_m, "injection radius (m)");
  require_positive(dose, "drug dose");
  const fem::PointLocator locator(op.space().mesh());
  if (!locator.locate(centre_m, 1e-9))
    throw InputError("injection location " + point_mm(centre_m) + " mm is outside the fluid mesh");
  const double r2 = radius_m * radius_m;
  Eigen::VectorXd c = fem::interpolate(op.space(), [&](const Eigen::Vector3d& x) {
    return std::exp(-(x - centre_m).squaredNorm() / r2);
  });
  if (!region_tags.empty()) {  // the Gaussian must not reach through a wall (the iris) into another chamber
    const auto& mesh = op.space().mesh();
    std::vector<char> inside(op.n_dofs(), 0);
    for (int cell = 0; cell < mesh.n_cells(); ++cell)
      if (std::find(region_tags.begin(), region_tags.end(), mesh.cell_region[cell]) != region_tags.end())
        for (int d : op.space().cell_dofs(cell)) inside[d] = 1;
    for (int i = 0; i < op.n_dofs(); ++i)
      if (!inside[i]) c(i) = 0.0;
  }
  if (c.maxCoeff() < 1e-3)
    throw InputError("injection radius " + std::to_string(radius_m * 1e3) +
                     " mm is not resolved by the mesh (no node within 2.6 radii of the centre)");
  c *= dose / op.integral(c);
  return c;
}

void check_injection_point(const std::function<int(const Eigen::Vector3d&)>& region_at, int ac_tag,
                           const Eigen::Vector3d& centre_m, double radius_m, const std::string& location_text) {
  const std::string where = "--location " + location_text + " mm: ";
  const int centre_region = region_at(centre_m);
  if (centre_region < 0) throw InputError(where + "the injection point is outside the fluid");
  if (centre_region != ac_tag) throw InputError(where + "the injection point is not in the anterior chamber");
  const char* names[3] = {"x", "y", "z"};
  for (int pass : {1, 3})  // the 6 axes, then the 8 diagonals (an axis names the wall more clearly)
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int n_nonzero = (dx != 0) + (dy != 0) + (dz != 0);
        if (n_nonzero != pass) continue;
        const Eigen::Vector3d dir = Eigen::Vector3d(dx, dy, dz).normalized();
        if (region_at(centre_m + radius_m * dir) == ac_tag) continue;
        std::string towards;
        const int d[3] = {dx, dy, dz};
        for (int k = 0; k < 3; ++k)
          if (d[k] != 0) towards += std::string(d[k] < 0 ? "-" : "+") + names[k];
        std::ostringstream r;
        r.precision(3);
        r << radius_m * 1e3;
        throw InputError(where + "the bolus around the injection point (1/e radius " + r.str() +
                         " mm, transport.injection_radius_mm) reaches out of the anterior chamber towards " + towards +
                         ": expected a point at least one bolus radius inside the chamber, clear of the iris, "
                         "cornea and pupil");
      }
}

double rod_signed_distance(const Rod& rod, const Eigen::Vector3d& x_m) {
  const Eigen::Vector3d d = x_m - rod.centre_m;
  const double axial = std::abs(d.dot(rod.axis)) - 0.5 * rod.length_m;
  const double radial = (d - d.dot(rod.axis) * rod.axis).norm() - 0.5 * rod.diameter_m;
  if (axial <= 0.0 && radial <= 0.0) return std::max(axial, radial);
  return std::hypot(std::max(axial, 0.0), std::max(radial, 0.0));
}

fem::ScalarFunction rod_indicator(const Rod& rod, double smoothing_m) {
  if (!(smoothing_m >= 0.0)) throw InputError("implant smoothing width must be >= 0, got " + std::to_string(smoothing_m));
  return [rod, smoothing_m](const Eigen::Vector3d& x) {
    const double s = rod_signed_distance(rod, x);
    if (smoothing_m == 0.0) return s <= 0.0 ? 1.0 : 0.0;
    return 0.5 * (1.0 - std::tanh(s / smoothing_m));
  };
}

fem::SupportBall rod_support(const Rod& rod, double smoothing_m) {
  return {rod.centre_m, std::hypot(0.5 * rod.length_m, 0.5 * rod.diameter_m) + kRodZeroWidths * smoothing_m};
}

Rod implant_rod(mesh::AnteriorSegmentParams params, double angle_deg) {
  params.with_implant = true;
  params.implant_angle_deg = angle_deg;
  const mesh::AnteriorSegmentGeometry g = mesh::derive_geometry(params);
  Rod rod;
  rod.centre_m = g.implant_centre_m;
  rod.axis = g.implant_axis.normalized();
  rod.length_m = params.implant_length_m;
  rod.diameter_m = params.implant_diameter_m;
  return rod;
}

void check_rod_in_mesh(const fem::FESpace& space, const Rod& rod, const std::string& key) {
  const fem::PointLocator locator(space.mesh());
  const auto [e1, e2] = orthonormal_frame(rod.axis);
  std::vector<Eigen::Vector3d> samples;
  constexpr int n_around = 16, n_along = 9;
  for (int k = 0; k < n_along; ++k) {
    const double s = (static_cast<double>(k) / (n_along - 1) - 0.5) * rod.length_m;
    const Eigen::Vector3d on_axis = rod.centre_m + s * rod.axis;
    samples.push_back(on_axis);
    for (int j = 0; j < n_around; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / n_around;
      samples.push_back(on_axis + 0.5 * rod.diameter_m * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
  }
  for (const auto& x : samples)
    if (!locator.locate(x, 1e-9))
      throw InputError(key + ": the implant rod leaves the fluid (surface point " + point_mm(x) +
                       " mm is outside the mesh)");
}

Eigen::VectorXd release_distribution(const TransportOperator& op, const fem::ScalarFunction& density,
                                     const std::vector<int>& region_tags, int quadrature_degree,
                                     const std::optional<fem::SupportBall>& support) {
  const Eigen::VectorXd galerkin = op.galerkin_load(density, region_tags, quadrature_degree, support);
  const double total = galerkin.sum();
  if (!(total > 0.0))
    throw InputError("release density has no mass on the mesh (int f = " + std::to_string(total) +
                     "): the source region misses every quadrature point");
  return op.load(density, region_tags, quadrature_degree, support) / total;
}

ReleaseSource implant_release(const TransportOperator& op, const Rod& rod, double smoothing_m, double dose,
                              double timescale_s) {
  require_positive(dose, "drug dose");
  require_positive(timescale_s, "implant release timescale (s)");
  require_positive(rod.length_m, "implant length (m)");
  require_positive(rod.diameter_m, "implant diameter (m)");
  ReleaseSource s;
  s.name = "implant";
  s.initial_mass = dose;
  s.rate_1_s = 1.0 / timescale_s;
  // the rod touches a few hundred cells of the mesh: visit only those (the cells skipped add
  // exact zeros, so the vector is the same to round-off; to the bit with one thread)
  s.distribution = release_distribution(op, rod_indicator(rod, smoothing_m), {}, 8, rod_support(rod, smoothing_m));
  return s;
}

ReleaseSource region_release(const TransportOperator& op, const std::vector<int>& region_tags, double dose,
                             double timescale_s) {
  require_positive(dose, "drug dose");
  require_positive(timescale_s, "implant release timescale (s)");
  if (region_tags.empty()) throw InputError("implant release: no region tags given");
  ReleaseSource s;
  s.name = "implant";
  s.initial_mass = dose;
  s.rate_1_s = 1.0 / timescale_s;
  s.distribution = release_distribution(
      op, [](const Eigen::Vector3d&) { return 1.0; }, region_tags, 2 * op.space().degree() + 2);
  return s;
}

LensRelease lens_release(const TransportOperator& op, const std::vector<int>& face_tags, double dose,
                         double timescale_s) {
  require_positive(dose, "drug dose");
  require_positive(timescale_s, "lens release timescale (s)");
  const Eigen::VectorXd g = op.boundary_load(face_tags, [](const Eigen::Vector3d&) { return 1.0; });
  const double area = g.sum();
  if (!(area > 0.0)) throw InputError("lens release: the flux faces have no area (wrong face tags?)");
  LensRelease lens;
  lens.area_m2 = area;
  lens.initial_flux = dose / (area * timescale_s);
  lens.source.name = "lens";
  lens.source.initial_mass = dose;
  lens.source.rate_1_s = 1.0 / timescale_s;
  lens.source.distribution = g / area;
  return lens;
}

}  // namespace aqueous::physics
