#pragma once
// Transient advection-diffusion of the dissolved drug, eq. (4) of
// ../shared/paper.md §2.2:  dc/dt + u.grad c - div(D grad c) = R  in the fluid
// (AC, PC, TM and implant pore fluid: every cell of the mesh), c in mol/m^3
// (or any mass unit per m^3: the operator is linear).
//
// Boundary conditions. Walls (cornea, iris, lens: u = 0) are impermeable; the
// inflow face (ciliary_inlet) admits drug-free aqueous humour and lets no drug
// out (Danckwerts with c_in = 0: total flux (u c - D grad c).n = 0); the outlet
// faces (tm_outlet) let advection carry drug out with zero diffusive flux
// (D grad c.n = 0). Boundary fluxes of the lens route (eq. 6) are loads.
//
// Weak form. Find c_h(t) in V_h (continuous P1 or P2) with, for all v in V_h,
// w = v + tau u_s.grad v (SUPG test function, u_s the reference flow):
//   (dc/dt, w)                                    (1) mass M + SUPG mass M_s
// - (c, u.grad v) + <(u.n) c, v>_out               (2) advection C(u), conservative form
// [ - ((div u) c, v) ]                             (3) divergence Div(u): subtracted only in the
//                                                      advective form, where (2) - (3) =
//                                                      (u.grad c, v) - <(u.n) c, v>_(boundary \ out)
// + (tau u_s.grad v, u.grad c)                     (4) SUPG streamline S(u)
// + D (grad c, grad v)                             (5) diffusion K (per unit D)
// - D (tau u_s.grad v, Lap c)                      (6) SUPG diffusion K_s (per unit D; zero for P1)
// = (R, w) + <J, v>_flux                           (7) sources (physics/transport_sources.hpp)
// The SUPG residual is the advective strong residual dc/dt + u.grad c - D Lap c - R,
// so (1), (4), (6), (7) together are consistent (the exact solution satisfies them
// for the exact, solenoidal u).
//
// Conservative vs advective form. The discrete u_h of Taylor-Hood is only
// weakly divergence-free: (q, div u_h) = 0 for P1 q. Testing (2) with v = 1
// gives exactly the outlet flux <(u.n) c, 1>_out, so the conservative form
// balances mass globally whatever div u_h is (in-fluid + cleared = dose to
// round-off), but c div u_h acts as a local source/sink. The advective form
// drops that term and instead creates -int (div u_h) c_h dx of drug. For P1 c
// on the flow's mesh that integral vanishes (c_h is a P1 pressure test
// function), and Div 1 = 0, so both forms then conserve mass and keep a
// uniform c; they differ by ((div u_h) c, v) for non-uniform c. For P2 c only
// the conservative form conserves. Both are assembled (Div(u) separately) and
// the form is a run parameter (physics/transport_solver.hpp); the default is
// conservative: exact balance for either degree. Measured on the `tiny` eye
// (tests/physics/test_transport_eye.cpp, upright flow, implant, t* = 0.2):
// int_AC |div u_h| <= 313 Q0 (the buoyant circulation), pupil flux error 0.35
// Q0; the two forms differ by 1.5 % of the dose in retention (0.421 vs 0.436),
// 4.5 % in the AC mean, 12 % in L2; the posterior chamber (behind the pupil
// gap, upstream of the drug) holds 1e-6 of the AC mean concentration with the
// conservative form, 1e-4 with the advective one. With a grad-div stabilised flow
// (gamma = 100 mu) the forms agree to 0.14 % of the dose (2.4 % in L2), while
// the flow change itself moves retention by 9 %: the accuracy of u_h matters
// far more than the form.
//
// Affine velocity. u = sum_i a_i u_i (physics/flow_basis.hpp: u_Q, u_b,x/y/z);
// (2), (3), (4) are assembled once per term i, the outflow functional
// q_i(c) = <(u_i.n) c, 1>_out too. SUPG would make the operator nonlinear in u
// (tau(|u|), and u appears in the test function); here the test function is
// frozen at a reference flow u_s = sum_i a_s,i u_i and a reference D_s: tau and
// u_s.grad v do not depend on the run's a and D, so the operator stays affine
// in (a, D). When the run's flow is the reference flow this is standard SUPG.
//
// Stabilisation parameter (per cell K, from the cell mean of u_s):
//   h_K  = 2 |u_s| / sum_a |u_s.grad lambda_a| / p      (Tezduyar's h_UGN, lambda_a the
//                                                        P1 barycentrics, p the degree)
//   Pe_K = |u_s| h_K / (2 D_s)                          (cell Peclet number)
//   tau  = h_K / (2 |u_s|) (coth Pe_K - 1/Pe_K)         (doubly asymptotic: -> h^2/(12 D) for
//                                                        Pe -> 0, h/(2|u|) for Pe -> inf)
// No time-step term in tau: CVODE's step changes continuously and tau must not.
//
// Quadrature: degree 2p + 2 on cells and faces (exact for (1)-(6) with P2 u
// and the piecewise-constant tau).
//
// Positivity. SUPG is not monotone: a bolus of radius 2.4 h at cell Peclet 40
// dips to -4 % of its maximum at first (Galerkin -7.6 %), -2.5 % later
// (Galerkin -4.7 %); lumping M makes it worse (-12 %), so M stays consistent
// (tests/physics/test_transport_routes.cpp, SupgStaysNearlyPositive). On the
// `normal` eye mesh (bimatoprost D, cell Pe up to 317) every route dips to
// -11..-14 % of the maximum while its source is sharper than the mesh (bolus
// R = 0.5 mm, the corneal flux boundary layer, a 0.2 mm rod smoothed over
// 0.05 mm) and to -2.5 % from t* ~ 0.5 on.
//
// Not implemented: porosity weighting of the pore fluid (dc/dt is not scaled
// by the porosity in the TM or implant), crosswind/shock-capturing terms,
// curved cells, adsorption or binding (R carries only the sources).
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/physics/affine_transport.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <optional>
#include <vector>

namespace aqueous::physics {


struct TransportDiscretisation {
  std::vector<int> outlet_tags;            ///< boundary faces where advection carries drug out (tm_outlet)
  bool supg = true;                        ///< add (1)-SUPG, (4), (6), (7)-SUPG
  Eigen::VectorXd reference_coefficients;  ///< a_s of the reference flow u_s (empty: all 1)
  double reference_diffusivity_m2_s = 0.0; ///< D_s > 0 of tau (required with supg)
};

/// Cell Peclet numbers Pe_K = |u| h_K / (2 D) of a flow (h_K as in the file comment).
struct PecletSummary {
  double max = 0.0;
  double mean = 0.0;        ///< volume-weighted
  double fraction_above_1 = 0.0;  ///< volume fraction of cells with Pe_K > 1
};

class TransportOperator {
public:
  /// Assembles (1)-(6) and the outflow functionals for every velocity term.
  /// @param[in] space           P1 or P2 space of c; must outlive this object
  /// @param[in] velocity_space  P2 (or P1) space of each velocity component, same mesh; must outlive this object
  /// @param[in] velocity_terms  u_i [m/s], each of size 3 * velocity_space.n_dofs() (u_x | u_y | u_z)
  /// @throws InputError for an empty or wrongly sized velocity term, spaces on different meshes,
  ///         an outlet tag without faces or on internal faces, reference coefficients of the wrong
  ///         size, or supg without a positive reference diffusivity
  TransportOperator(const fem::FESpace& space, const fem::FESpace& velocity_space,
                    std::vector<Eigen::VectorXd> velocity_terms, TransportDiscretisation options);

  const fem::FESpace& space() const { return *space_; }
  const fem::FESpace& velocity_space() const { return *velocity_space_; }
  const TransportDiscretisation& options() const { return options_; }
  int n_dofs() const { return space_->n_dofs(); }
  int n_velocity_terms() const { return static_cast<int>(velocity_terms_.size()); }
  const Eigen::VectorXd& velocity_term(int i) const { return velocity_terms_.at(i); }

  /// (1) M = (phi_j, phi_i), symmetric positive definite; the L2 inner product.
  const SparseMatrix& mass() const { return affine_.mass; }
  /// (1) M_s = (phi_j, tau u_s.grad phi_i); its column sums are zero.
  const SparseMatrix& supg_mass() const { return affine_.supg_mass; }
  /// (5) K = (grad phi_j, grad phi_i), per unit D.
  const SparseMatrix& diffusion() const { return diffusion_; }
  /// (6) K_s = -(Lap phi_j, tau u_s.grad phi_i), per unit D (zero for P1).
  const SparseMatrix& supg_diffusion() const { return supg_diffusion_; }
  /// (2) C_i = -(phi_j, u_i.grad phi_i) + <(u_i.n) phi_j, phi_i>_out.
  const SparseMatrix& advection(int i) const { return affine_.advection.at(i); }
  /// (3) Div_i = ((div u_i) phi_j, phi_i).
  const SparseMatrix& divergence(int i) const { return affine_.divergence.at(i); }
  /// (4) S_i = (u_i.grad phi_j, tau u_s.grad phi_i).
  const SparseMatrix& supg_advection(int i) const { return affine_.supg_advection.at(i); }
  /// q_i(phi_j) = <(u_i.n) phi_j, 1>_out: outflow of c through the outlet is q . c [amount/s].
  const Eigen::VectorXd& outflow(int i) const { return affine_.outflow.at(i); }
  /// All of them as the affine operator (affine_transport.hpp), diffusion = K + K_s: what
  /// the time integration and the reduced models use.
  const AffineTransportOperator& affine() const { return affine_; }

  /// M + M_s, the matrix of dc/dt.
  SparseMatrix effective_mass() const { return affine_.effective_mass(); }
  /// sum_i a_i (C_i [- Div_i] + S_i) + D (K + K_s): M_eff dc/dt + A c = loads.
  /// @throws InputError for coefficients of the wrong size or D < 0
  SparseMatrix system_matrix(const Eigen::VectorXd& coefficients, double diffusivity_m2_s,
                             AdvectionForm form) const {
    return affine_.system_matrix(coefficients, diffusivity_m2_s, form);
  }
  /// sum_i a_i q_i.
  Eigen::VectorXd outflow_functional(const Eigen::VectorXd& coefficients) const {
    return affine_.outflow_functional(coefficients);
  }
  /// sum_i a_i 1^T Div_i: int (div u_h) c dx = d . c.
  Eigen::VectorXd divergence_functional(const Eigen::VectorXd& coefficients) const {
    return affine_.divergence_functional(coefficients);
  }
  /// The velocity sum_i a_i u_i.
  Eigen::VectorXd velocity(const Eigen::VectorXd& coefficients) const;

  /// (7) (f, phi_i + tau u_s.grad phi_i) over the cells of region_tags (all if empty).
  /// @param[in] f  thread-safe, called at quadrature points
  /// @param[in] quadrature_degree  -1: 2p + 2
  /// @param[in] support  f vanishes outside it (fem::SupportBall)
  Eigen::VectorXd load(const fem::ScalarFunction& f, const std::vector<int>& region_tags = {},
                       int quadrature_degree = -1, const std::optional<fem::SupportBall>& support = std::nullopt) const;
  /// (7) Galerkin part (f, phi_i) only.
  Eigen::VectorXd galerkin_load(const fem::ScalarFunction& f, const std::vector<int>& region_tags = {},
                                int quadrature_degree = -1,
                                const std::optional<fem::SupportBall>& support = std::nullopt) const;
  /// (7) <g, phi_i> over the faces tagged face_tags (boundary flux; no SUPG term).
  Eigen::VectorXd boundary_load(const std::vector<int>& face_tags, const fem::ScalarFunction& g) const;

  /// int c_h dx = 1^T M c.
  double integral(const Eigen::VectorXd& c) const;
  /// int_fluid 1 dx (volume of the mesh) [m^3].
  double volume_m3() const { return volume_m3_; }

  /// tau of every cell [s] (0 without SUPG).
  const std::vector<double>& cell_tau_s() const { return tau_; }
  /// h_K of every cell for a flow (h_UGN of the file comment; 0 where u = 0) [m].
  std::vector<double> cell_length_m(const Eigen::VectorXd& coefficients) const;
  /// Cell Peclet numbers of the flow sum a_i u_i with diffusivity D.
  PecletSummary peclet(const Eigen::VectorXd& coefficients, double diffusivity_m2_s) const;

private:
  void assemble();

  const fem::FESpace* space_;
  const fem::FESpace* velocity_space_;
  std::vector<Eigen::VectorXd> velocity_terms_;
  TransportDiscretisation options_;
  Eigen::VectorXd reference_velocity_;
  std::vector<double> tau_;
  double volume_m3_ = 0.0;
  AffineTransportOperator affine_;
  SparseMatrix diffusion_, supg_diffusion_;  ///< K and K_s (affine_.diffusion is their sum)
};

}  // namespace aqueous::physics
