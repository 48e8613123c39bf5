#pragma once
// Drug sources of the three delivery routes (paper §2.2 "Delivered dose",
// eqs. 5-7), separable in time x space so that the reduced model can project
// the space part once (../shared/DESIGN.md, "Linearity is the lever").
//
//   injection  initial condition c0 = dose * g / int g_h, g(x) = exp(-|x - x0|^2 / R^2)
//              (R the 1/e radius of the bolus); c0 is the nodal interpolant of g
//              scaled so that int c_h(0) dx = dose exactly (discretely, 1^T M c0).
//   implant    undissolved drug m_un(t) in the implant, dm_un/dt = -gamma m_un
//              (eq. 5, lumped over the implant), released as R = gamma m_un(t) f(x)
//              with int f = 1: total release = dose. f is the normalised (smoothed)
//              indicator of the rod, an immersed porous region on the fixed mesh
//              (../shared/DESIGN.md "One background mesh"), or of the implant cells
//              of a conforming mesh.
//   lens       flux J(t) = J0 exp(-t/tau) into the fluid on the `cornea` faces (eq. 6),
//              J0 = dose / (A_lens tau) (eq. 7, A_lens the discrete cornea area).
//              Written as the release of a reservoir m(t) = dose exp(-t/tau):
//              J(t) A_lens = m(t)/tau, with the space part <1, v>_cornea / A_lens.
// Both release routes are a ReleaseSource {m0, k, s}: the time integrator
// carries m(t) as an unknown (m' = -k m) and adds k m(t) s to the load, so
// in-fluid + cleared + in-source = dose holds to round-off
// (physics/transport_solver.hpp). The vector s includes the SUPG part of the
// load (transport.hpp (7)); its entries sum to 1 (the SUPG part sums to 0).
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/anterior_segment_params.hpp"
#include "aqueous/physics/transport.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace aqueous::physics {

/// A first-order release reservoir: m' = -k m, load k m(t) s.
struct ReleaseSource {
  std::string name;              ///< "implant", "lens", ...
  double initial_mass = 0.0;     ///< m0 >= 0 [amount, e.g. kg or mol]
  double rate_1_s = 0.0;         ///< k > 0: gamma (implant) or 1/tau (lens) [1/s]
  Eigen::VectorXd distribution;  ///< s, load vector of the unit-integral release density (sum 1)
};

/// Straight cylindrical rod (the Durysta implant).
struct Rod {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  ///< unit direction
  double length_m = 0.0;
  double diameter_m = 0.0;
};

/// Injection initial condition (see file comment).
/// @param[in] centre_m  bolus centre, inside the mesh
/// @param[in] radius_m  1/e radius R > 0
/// @param[in] dose      amount > 0 (int c_h = dose)
/// @param[in] region_tags  if not empty, g is set to zero at the dofs of no cell of these regions
///                         (the anterior chamber: the Gaussian must not reach through the iris)
/// @throws InputError naming injection.location / radius / dose for a centre outside the
///         mesh, a non-positive radius or dose, or a bolus that no dof resolves (g < 1e-3 at every dof)
Eigen::VectorXd injection_bolus(const TransportOperator& op, const Eigen::Vector3d& centre_m, double radius_m,
                                double dose, const std::vector<int>& region_tags = {});

/// Checks that the bolus of eq. (7) fits in the anterior chamber: its centre and the 14 points
/// one 1/e radius away from it (along the axes and the diagonals) lie in cells of region
/// ac_tag. A point on the iris, at the corneal apex or in the pupil (the bolus reaching the
/// posterior chamber) is refused: the Gaussian would be cut by the wall, and the dose placed
/// elsewhere than the user asked.
/// @param[in] region_at  the region tag of the cell holding a point, -1 outside the mesh
/// @param[in] location_text  the point as the user gave it, in mm (for the message)
/// @throws InputError "--location <text> mm: ..." naming the radius key and the direction
void check_injection_point(const std::function<int(const Eigen::Vector3d&)>& region_at, int ac_tag,
                           const Eigen::Vector3d& centre_m, double radius_m, const std::string& location_text);

/// Signed distance from x to the surface of the finite cylinder (negative inside) [m].
double rod_signed_distance(const Rod& rod, const Eigen::Vector3d& x_m);
/// Smoothed indicator chi = (1 - tanh(s / delta)) / 2 of the rod, s the signed distance;
/// delta = 0 gives the sharp indicator (1 inside, 0 outside).
fem::ScalarFunction rod_indicator(const Rod& rod, double smoothing_m);
/// A ball outside which rod_indicator is exactly 0.0 in double precision: the rod's bounding
/// sphere widened by kRodZeroWidths smoothing widths (1 - tanh(x) rounds to 0 for x > 19.1).
inline constexpr double kRodZeroWidths = 24.0;
fem::SupportBall rod_support(const Rod& rod, double smoothing_m);
/// The rod of the implant at an angular position along the iridocorneal angle
/// (mesh::derive_geometry with the implant enabled: lying on the iris, tangent to the angle).
/// @param[in] angle_deg  0 = inferior (6 o'clock, -x), positive towards +y (nasal in the paper's convention)
/// @throws InputError if the rod does not fit (mesh::derive_geometry's message)
Rod implant_rod(mesh::AnteriorSegmentParams params, double angle_deg);
/// Checks that the rod's surface (and axis) lies in the mesh: samples 2 x 16 points on
/// the end caps' rims, 16 x 9 on the side and the axis.
/// @throws InputError naming key and the first sample point outside the mesh [mm]
void check_rod_in_mesh(const fem::FESpace& space, const Rod& rod, const std::string& key);

/// s = load(f) / int f_h: the distribution of a release with density proportional to f.
/// @param[in] density             f >= 0, thread-safe
/// @param[in] region_tags         cells where f is integrated (all if empty)
/// @param[in] quadrature_degree   of the cell rule (default 8: f may be sharp)
/// @param[in] support             f is 0 outside it (cells beyond it are skipped)
/// @throws InputError if int f_h <= 0 (the density misses every quadrature point)
Eigen::VectorXd release_distribution(const TransportOperator& op, const fem::ScalarFunction& density,
                                     const std::vector<int>& region_tags = {}, int quadrature_degree = 8,
                                     const std::optional<fem::SupportBall>& support = std::nullopt);

/// Implant release from an immersed rod (smoothed indicator) with rate gamma = 1 / timescale.
/// @throws InputError for a non-positive dose or timescale, negative smoothing
ReleaseSource implant_release(const TransportOperator& op, const Rod& rod, double smoothing_m, double dose,
                              double timescale_s);
/// Implant release uniform over the cells of region_tags (conforming implant mesh).
ReleaseSource region_release(const TransportOperator& op, const std::vector<int>& region_tags, double dose,
                             double timescale_s);

struct LensRelease {
  ReleaseSource source;          ///< m0 = dose, k = 1/tau, s = <1, phi_i>_cornea / A_lens
  double area_m2 = 0.0;          ///< A_lens, the discrete area of the flux faces
  double initial_flux = 0.0;     ///< J0 = dose / (A_lens tau) [amount / (m^2 s)], eq. (7)
};
/// Lens route (eqs. 6-7) on the faces tagged face_tags (the cornea).
/// @throws InputError for a non-positive dose or timescale, or tags without faces
LensRelease lens_release(const TransportOperator& op, const std::vector<int>& face_tags, double dose,
                         double timescale_s);

}  // namespace aqueous::physics
