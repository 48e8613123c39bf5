#pragma once
// Fluxes and local mass balance of a finite-element velocity field.
//
//   face flux      Phi_Gamma = int_Gamma u_h . n ds     (n out of the domain on
//                  outer faces, out of a chosen region on internal interfaces)
//   net outflow    Phi_R     = int_R div u_h dx = flux out of the closed boundary
//                  of region R (divergence theorem, exact for continuous u_h)
//   divergence     ||div u_h||_L2(R), the pointwise mass error of Taylor-Hood
//
// Velocity layout (the one of physics/stokes.hpp): one vector of size
// 3 * n_dofs(space), blocks u_x | u_y | u_z of a scalar Lagrange space.
// Taylor-Hood conserves mass weakly: the total boundary flux of a solution
// vanishes to solver precision, but Phi_R of a sub-region (the anterior
// chamber) or the flux through an internal interface (the pupil) carry the
// discretisation error; these functions measure it.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/mesh.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

namespace aqueous::physics {

/// The cells on either side of every tagged mesh face (outer boundary faces
/// have one, internal interface faces two), for oriented normals.
class FaceAdjacency {
public:
  /// @param[in] mesh  must outlive this object
  /// @throws InputError if a tagged face is not a face of any cell, or of more than two
  explicit FaceAdjacency(const mesh::Mesh& mesh);

  /// Adjacent cells of mesh face f: {c0, c1}, c1 = -1 on the outer boundary.
  const std::array<int, 2>& cells(int f) const { return cells_[f]; }
  bool is_boundary(int f) const { return cells_[f][1] < 0; }
  /// +1 if the listed normal (b-a) x (c-a) of face f points out of cell c, -1 if into it.
  /// @pre c is one of cells(f)
  double orientation(int f, int c) const { return c == cells_[f][0] ? sign_[f][0] : sign_[f][1]; }
  /// Unit normal of face f pointing out of cell c.
  Eigen::Vector3d normal_out_of(int f, int c) const;
  /// Sign making the listed normal of face f point out of the domain (boundary
  /// face) or out of region_tag (internal face, or boundary face of that region).
  /// @throws InputError if the face is internal and no region is given, or if
  ///         neither adjacent cell lies in the given region
  double orientation_out_of(int f, std::optional<int> region_tag) const;
  const mesh::Mesh& mesh() const { return *mesh_; }

private:
  const mesh::Mesh* mesh_;
  std::vector<std::array<int, 2>> cells_;
  std::vector<std::array<double, 2>> sign_;
};

/// Flux int_Gamma u_h . n ds [m^3/s] through the faces tagged face_tag.
/// @param[in] velocity_space  scalar Lagrange space of each component
/// @param[in] velocity_m_s    size 3 * velocity_space.n_dofs() (u_x | u_y | u_z)
/// @param[in] out_of_region   orientation on internal faces (required there); on
///                            boundary faces the normal is outward of the domain
///                            (and the region, if given, must be the adjacent one)
/// Positive = out of the domain / region.
/// @throws InputError for a size mismatch or a missing orientation
double face_flux(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                 const FaceAdjacency& adjacency, int face_tag, std::optional<int> out_of_region = std::nullopt);

/// Net outflow int_R div u_h dx [m^3/s] of the cells of region_tags (all cells
/// if empty) = flux out of their closed boundary. Zero for an exactly
/// divergence-free field.
double net_outflow(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                   const std::vector<int>& region_tags = {});

/// ||div u_h||_L2 over region_tags (all cells if empty) [m^3/2 / s].
double divergence_l2_norm(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                          const std::vector<int>& region_tags = {});

/// Component i (0, 1, 2) of a velocity vector, a copy of size velocity_space.n_dofs().
Eigen::VectorXd velocity_component(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s, int i);

}  // namespace aqueous::physics
