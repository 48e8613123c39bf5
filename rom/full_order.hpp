#pragma once
// What the reduced model needs of the full order, as plain data (../shared/STYLE.md:
// rom/ sees the full order only through sparse matrices, vectors and files; the
// one adapter to physics::TransportOperator is rom/transport_adapter.hpp).
//
// The semi-discrete transport problem of physics/transport.hpp (P1 or P2 c, n dofs):
//   M_eff c' + A(a, D) c = sum_k k_k m_k(t) s_k,    m_k' = -k_k m_k,    c(0) = c0,
//   M_eff   = M + M_s                                           (mass + SUPG mass)
//   A(a, D) = sum_i a_i (C_i + S_i [- Div_i]) + D (K + K_s)      ([..] advective form only)
//   cleared mass m_out' = q(a) . c,  q(a) = sum_i a_i q_i;  created (advective form)
//   m_div' = d(a) . c,  d(a) = sum_i a_i Div_i^T 1.
// a = coefficients of the affine flow basis (inflow, buoyancy x, y, z), D the diffusivity.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace aqueous::rom {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// Weak form of the advection term (physics::AdvectionForm, mirrored so rom/ stays plain).
enum class AdvectionForm { conservative, advective };
std::string_view to_string(AdvectionForm form);
/// "conservative" | "advective". @throws InputError naming `key` otherwise.
AdvectionForm advection_form_from_string(std::string_view name, std::string_view key = "form");

/// Delivery route: the source model of a trained reduced model.
enum class Route { injection, implant, lens };
std::string_view to_string(Route route);
/// "injection" | "implant" | "lens". @throws InputError naming `key` otherwise.
Route route_from_string(std::string_view name, std::string_view key = "route");

/// The linear tetrahedral mesh of the P1 dofs (vertices), for local source work
/// (injection point location). Read from the /mesh group of a snapshot file.
struct MeshData {
  std::vector<Eigen::Vector3d> vertices;      ///< [m]
  std::vector<std::array<int, 4>> cells;      ///< 0-based vertex ids
  std::vector<int> cell_region;               ///< region tag per cell
  std::vector<std::string> region_names;      ///< names of the region tags (parallel to region_tags)
  std::vector<int> region_tags;
  int n_vertices() const { return static_cast<int>(vertices.size()); }
  int n_cells() const { return static_cast<int>(cells.size()); }
  /// Tag of a named region. @throws InputError naming the region if absent.
  int region_tag(std::string_view name) const;
};

/// The full-order matrices of physics::TransportOperator, one per affine term.
struct FullOrderOperators {
  SparseMatrix mass;                          ///< M (symmetric positive definite)
  SparseMatrix supg_mass;                     ///< M_s (column sums 0)
  SparseMatrix diffusion;                     ///< K + K_s (per unit D)
  std::vector<SparseMatrix> advection;        ///< C_i
  std::vector<SparseMatrix> supg_advection;   ///< S_i
  std::vector<SparseMatrix> divergence;       ///< Div_i
  std::vector<Eigen::VectorXd> outflow;       ///< q_i

  int n_dofs() const { return static_cast<int>(mass.rows()); }
  int n_velocity_terms() const { return static_cast<int>(advection.size()); }
  SparseMatrix effective_mass() const { return mass + supg_mass; }
  /// A(a, D) of the file comment. @throws InputError for a wrong number of coefficients or D < 0.
  SparseMatrix system_matrix(const Eigen::VectorXd& coefficients, double diffusivity_m2_s,
                             AdvectionForm form) const;
  Eigen::VectorXd outflow_functional(const Eigen::VectorXd& coefficients) const;
  Eigen::VectorXd divergence_functional(const Eigen::VectorXd& coefficients) const;
  /// Sizes agree (n x n everywhere, one C_i, S_i, Div_i, q_i per term).
  /// @throws InputError describing the first mismatch
  void check() const;
};

/// A linear output y = w . c of the full-order field (e.g. the drug mass in a
/// region, w = M chi_region), with the region's volume for means (y / volume).
struct OutputFunctional {
  std::string name;
  Eigen::VectorXd weights;  ///< w (n)
  double volume_m3 = 0.0;   ///< > 0 for a mean concentration y / volume
};

}  // namespace aqueous::rom
