// Mesh-size presets and the analytic size function (see mesh_sizing.hpp).
#include "aqueous/mesh/mesh_sizing.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace aqueous::mesh {
namespace {

/// Distance in the meridional (r, z) half-plane from q to the segment a-b.
double segment_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double s = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (q - (a + s * ab)).norm();
}

/// Distance from x to a solid cylinder (centre c, unit axis e, length L, radius R); 0 inside.
double rod_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& c, const Eigen::Vector3d& e, double L,
                    double R) {
  const Eigen::Vector3d v = x - c;
  const double along = std::abs(v.dot(e)) - L / 2;
  const double radial = (v - v.dot(e) * e).norm() - R;
  return std::hypot(std::max(along, 0.0), std::max(radial, 0.0));
}

struct Preset {
  const char* name;
  MeshSizing sizing;
};

/// The `coarse` size function (sizes in mm).
MeshSizing reference_sizing() {
  MeshSizing s;
  s.h_bulk_m = 0.50e-3;
  s.h_wall_m = 0.35e-3;
  s.h_tm_m = 0.21e-3;
  s.h_pupil_m = 0.08e-3;
  s.h_implant_m = 0.03e-3;  // ~21 segments round the 0.2 mm rod
  s.h_min_m = 0.05e-3;
  s.n_across_gap = 1.5;
  s.growth = 0.4;
  return s;
}

/// Uniform refinement of the reference: h(x) -> factor * h(x) everywhere (sizes,
/// growth, and gap/n), so element counts scale like factor^-3.
MeshSizing scaled(const char* name, double factor) {
  MeshSizing s = reference_sizing();
  s.name = name;
  for (double* h : {&s.h_bulk_m, &s.h_wall_m, &s.h_tm_m, &s.h_pupil_m, &s.h_implant_m, &s.h_min_m, &s.growth})
    *h *= factor;
  s.n_across_gap /= factor;
  return s;
}

/// `tiny` is for tests: coarser everywhere, faster growth, fewer than one
/// element across the PC gap; the implant keeps ~16 segments round its
/// circumference so its volume stays within a few percent.
MeshSizing tiny_sizing() {
  MeshSizing s = scaled("tiny", 2.6);
  s.growth = 0.6;
  s.h_implant_m = 0.04e-3;
  return s;
}

const std::array<Preset, 5>& presets() {
  // Factors 0.69, 0.49, 0.345 give ~2.7-3x more elements per level.
  static const std::array<Preset, 5> table = {{
      {"tiny", tiny_sizing()},
      {"coarse", scaled("coarse", 1.0)},
      {"normal", scaled("normal", 0.69)},
      {"fine", scaled("fine", 0.49)},
      {"finer", scaled("finer", 0.345)},
  }};
  return table;
}

}  // namespace

std::vector<std::string> mesh_preset_names() {
  std::vector<std::string> names;
  for (const auto& p : presets()) names.emplace_back(p.name);
  return names;
}

MeshSizing mesh_preset(std::string_view name) {
  for (const auto& p : presets())
    if (name == p.name) return p.sizing;
  std::string valid;
  for (const auto& n : mesh_preset_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw InputError("mesh.preset = '" + std::string(name) + "' is not a mesh preset; expected one of: " + valid);
}

double mesh_size_m(const AnteriorSegmentGeometry& g, const MeshSizing& s, const Eigen::Vector3d& x) {
  const auto& p = g.params;
  const double r = std::hypot(x.x(), x.y()), z = x.z();
  const Eigen::Vector2d q(r, z);
  const double t = p.iris_thickness_m, rp = p.pupil_radius_m, r0 = g.iris_root_radius_m, a = g.tm_inner_radius_m;
  const double Rcb = g.ciliary_radius_m;

  double h = s.h_bulk_m;

  // Walls: cornea and lens spheres, and the three iris faces.
  const double d_cornea = std::abs(std::hypot(r, z - g.cornea_centre_z_m) - p.cornea_radius_m);
  const double d_lens = std::abs(std::hypot(r, z - g.lens_centre_z_m) - p.lens_radius_m);
  const double d_iris = std::min({segment_distance(q, {rp, 0.0}, {r0, 0.0}), segment_distance(q, {rp, -t}, {rp, 0.0}),
                                  segment_distance(q, {rp, -t}, {Rcb, -t})});
  h = std::min(h, s.h_wall_m + s.growth * std::min({d_cornea, d_lens, d_iris}));

  // Pupil margin and AC/PC interface: the segment r = r_p from the lens to z = 0.
  const double d_pupil = segment_distance(q, {rp, g.lens_z(rp)}, {rp, 0.0});
  h = std::min(h, s.h_pupil_m + s.growth * d_pupil);

  // Trabecular meshwork: zero inside the wedge, else distance to its inner and bottom faces.
  const bool in_tm = r >= a && z >= 0.0 && std::hypot(r, z - g.cornea_centre_z_m) <= p.cornea_radius_m;
  const double d_tm = in_tm ? 0.0
                            : std::min(segment_distance(q, {a, 0.0}, {a, g.cornea_z(a)}),
                                       segment_distance(q, {a, 0.0}, {r0, 0.0}));
  h = std::min(h, s.h_tm_m + s.growth * d_tm);

  // Posterior chamber: resolve the local gap height with n_across elements.
  if (r >= rp && r <= Rcb && z <= -t) h = std::min(h, std::max(s.h_min_m, g.pc_gap(r) / s.n_across_gap));

  if (s.h_angle_band_m > 0.0) {
    // Ring swept by the rod cross-section round the axis, from the innermost
    // position a tangent rod of the given length reaches to the TM interface.
    const double d = p.implant_diameter_m, c = p.implant_clearance_m, L = p.implant_length_m;
    const double outer = a - c - d / 2;
    const double r_in = std::sqrt(std::max(outer * outer - L * L / 4, 0.0)) - d / 2 - c;
    const double dr = std::max({r_in - r, r - a, 0.0}), dz = std::max({-z, z - (2 * c + d), 0.0});
    h = std::min(h, s.h_angle_band_m + s.growth * std::hypot(dr, dz));
  }

  if (p.with_implant) {
    const double d_rod =
        rod_distance(x, g.implant_centre_m, g.implant_axis, p.implant_length_m, p.implant_diameter_m / 2);
    h = std::min(h, s.h_implant_m + s.growth * d_rod);
  }
  return h;
}

}  // namespace aqueous::mesh
