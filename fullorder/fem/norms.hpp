#pragma once
// Norms, errors and integrals of finite-element fields.
//
//   ||u||_L2            = ( int_Omega u^2 dx )^1/2
//   ||u - u_ex||_L2     = ( int_Omega (u - u_ex)^2 dx )^1/2
//   |u - u_ex|_H1       = ( int_Omega |grad u - grad u_ex|^2 dx )^1/2
//   int_Omega_r u dx,   int_Gamma_t u ds,   int_Omega_r f dx
// Quadrature: exact (2p) for norms of the field itself; 2p+3 by default
// against a general exact solution (quadrature_degree = -1).
#include "aqueous/fem/fe_space.hpp"

#include <Eigen/Core>

namespace aqueous::fem {

/// L2 norm of the field u [u * m^3/2].
double l2_norm(const FESpace& space, const Eigen::VectorXd& u);
/// H1 seminorm ||grad u||_L2 of the field u.
double h1_seminorm(const FESpace& space, const Eigen::VectorXd& u);
/// L2 error against the exact solution (called concurrently, must be thread-safe).
double l2_error(const FESpace& space, const Eigen::VectorXd& u, const ScalarFunction& exact,
                int quadrature_degree = -1);
/// H1 seminorm of the error against the exact gradient (thread-safe callable).
double h1_seminorm_error(const FESpace& space, const Eigen::VectorXd& u, const VectorFunction& exact_gradient,
                         int quadrature_degree = -1);

/// Integral of the field u over the cells of region_tag [u * m^3].
double integrate(const FESpace& space, const Eigen::VectorXd& u, int region_tag);
/// Integral of the field u over the whole mesh [u * m^3].
double integrate(const FESpace& space, const Eigen::VectorXd& u);
/// Integral of the field u over the mesh faces tagged face_tag [u * m^2].
double integrate_boundary(const FESpace& space, const Eigen::VectorXd& u, int face_tag);
/// Integral of a function over the cells of region_tag [f * m^3].
double integrate_function(const mesh::Mesh& mesh, const ScalarFunction& f, int region_tag, int quadrature_degree);
/// Integral of a function over the mesh faces tagged face_tag [f * m^2].
double integrate_function_boundary(const mesh::Mesh& mesh, const ScalarFunction& f, int face_tag,
                                   int quadrature_degree);
/// Volume of region_tag by quadrature [m^3] (same as mesh::region_volume).
double volume(const mesh::Mesh& mesh, int region_tag);
/// Area of the faces tagged face_tag by quadrature [m^2] (same as mesh::boundary_area).
double area(const mesh::Mesh& mesh, int face_tag);

}  // namespace aqueous::fem
