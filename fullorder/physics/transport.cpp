// Assembly of the transport operator (1)-(6) of transport.hpp, one set of
// advection matrices per affine velocity term.
#include "aqueous/physics/transport.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/cell_values.hpp"
#include "aqueous/fem/lagrange.hpp"
#include "aqueous/fem/quadrature.hpp"
#include "aqueous/physics/flow_flux.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace aqueous::physics {
namespace {

/// Reference tables of the velocity basis at the points of one tetrahedral rule.
struct VelocityTables {
  std::vector<fem::ShapeValues> values;
  std::vector<fem::TetShapeGradients> gradients;

  VelocityTables(int velocity_degree, int quadrature_degree) {
    const fem::TetRule rule = fem::tet_quadrature(quadrature_degree);
    for (const auto& xi : rule.points) {
      values.push_back(fem::tet_shape_values(velocity_degree, xi));
      gradients.push_back(fem::tet_shape_gradients(velocity_degree, xi));
    }
  }
  int n_points() const { return static_cast<int>(values.size()); }
};

/// Velocity and its divergence at the quadrature points of one cell.
struct CellFlow {
  std::vector<Eigen::Vector3d> u;
  std::vector<double> div;
};

void evaluate_flow(const fem::FESpace& velocity_space, const VelocityTables& tables,
                   const fem::CellGeometry& geometry, int cell, const Eigen::VectorXd& velocity, CellFlow& out) {
  const int n = velocity_space.n_dofs();
  const auto dofs = velocity_space.cell_dofs(cell);
  const int nq = tables.n_points();
  out.u.assign(nq, Eigen::Vector3d::Zero());
  out.div.assign(nq, 0.0);
  for (int q = 0; q < nq; ++q) {
    for (int a = 0; a < static_cast<int>(dofs.size()); ++a) {
      const Eigen::Vector3d nodal(velocity(dofs[a]), velocity(n + dofs[a]), velocity(2 * n + dofs[a]));
      out.u[q] += tables.values[q](a) * nodal;
      const Eigen::Vector3d grad = geometry.inverse_transpose * tables.gradients[q].row(a).transpose();
      out.div[q] += grad.dot(nodal);
    }
  }
}

/// Physical gradients of the four barycentric coordinates (rows).
Eigen::Matrix<double, 4, 3> barycentric_gradients(const fem::CellGeometry& geometry) {
  Eigen::Matrix<double, 4, 3> reference;
  reference << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::Matrix<double, 4, 3> g;
  for (int a = 0; a < 4; ++a) g.row(a) = (geometry.inverse_transpose * reference.row(a).transpose()).transpose();
  return g;
}

/// Laplacians of the P2 basis on an affine cell (constant): 4 |grad l_a|^2 at
/// vertices, 8 grad l_a . grad l_b at edge (a, b); zero for P1.
Eigen::VectorXd shape_laplacians(int degree, const fem::CellGeometry& geometry) {
  if (degree == 1) return Eigen::VectorXd::Zero(4);
  const auto g = barycentric_gradients(geometry);
  Eigen::VectorXd lap(10);
  for (int a = 0; a < 4; ++a) lap(a) = 4.0 * g.row(a).squaredNorm();
  for (int e = 0; e < 6; ++e) lap(4 + e) = 8.0 * g.row(fem::kTetEdges[e][0]).dot(g.row(fem::kTetEdges[e][1]));
  return lap;
}

/// h_UGN = 2 |u| / sum_a |u.grad lambda_a| / p for a cell-mean velocity u (0 if u = 0).
double streamline_length(const fem::CellGeometry& geometry, const Eigen::Vector3d& u, int degree) {
  const double speed = u.norm();
  if (speed == 0.0) return 0.0;
  const auto g = barycentric_gradients(geometry);
  double s = 0.0;
  for (int a = 0; a < 4; ++a) s += std::abs(g.row(a).dot(u));
  return s > 0.0 ? 2.0 * speed / s / degree : 0.0;
}

/// tau = h/(2|u|) (coth Pe - 1/Pe), Pe = |u| h / (2 D); series for small Pe.
double supg_tau(double speed, double h, double diffusivity) {
  if (speed == 0.0 || h == 0.0) return 0.0;
  const double pe = speed * h / (2.0 * diffusivity);
  const double xi = pe < 1e-3 ? pe / 3.0 - pe * pe * pe / 45.0 : 1.0 / std::tanh(pe) - 1.0 / pe;
  return h / (2.0 * speed) * xi;
}

/// Cell mean of a velocity field (exact for P2 with the degree-2 rule).
Eigen::Vector3d cell_mean_velocity(const fem::FESpace& velocity_space, const VelocityTables& mean_tables,
                                   const fem::TetRule& mean_rule, const fem::CellGeometry& geometry, int cell,
                                   const Eigen::VectorXd& velocity) {
  CellFlow flow;
  evaluate_flow(velocity_space, mean_tables, geometry, cell, velocity, flow);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double w = 0.0;
  for (int q = 0; q < mean_rule.n_points(); ++q) {
    mean += mean_rule.weights[q] * flow.u[q];
    w += mean_rule.weights[q];
  }
  return mean / w;
}

}  // namespace

TransportOperator::TransportOperator(const fem::FESpace& space, const fem::FESpace& velocity_space,
                                     std::vector<Eigen::VectorXd> velocity_terms, TransportDiscretisation options)
    : space_(&space), velocity_space_(&velocity_space), velocity_terms_(std::move(velocity_terms)),
      options_(std::move(options)) {
  if (&space.mesh() != &velocity_space.mesh())
    throw InputError("transport: the concentration and velocity spaces are on different meshes");
  if (velocity_terms_.empty()) throw InputError("transport: at least one velocity term is needed");
  const Eigen::Index nv = 3 * static_cast<Eigen::Index>(velocity_space.n_dofs());
  for (std::size_t i = 0; i < velocity_terms_.size(); ++i)
    if (velocity_terms_[i].size() != nv)
      throw InputError("transport: velocity term " + std::to_string(i) + " has " +
                       std::to_string(velocity_terms_[i].size()) + " entries, expected 3 x " +
                       std::to_string(velocity_space.n_dofs()) + " (a flow field of another mesh?)");
  if (options_.reference_coefficients.size() == 0)
    options_.reference_coefficients = Eigen::VectorXd::Ones(n_velocity_terms());
  if (options_.reference_coefficients.size() != n_velocity_terms())
    throw InputError("transport: " + std::to_string(options_.reference_coefficients.size()) +
                     " reference coefficients for " + std::to_string(n_velocity_terms()) + " velocity terms");
  if (options_.supg && !(options_.reference_diffusivity_m2_s > 0.0))
    throw InputError("transport: SUPG needs a positive reference diffusivity, got " +
                     std::to_string(options_.reference_diffusivity_m2_s));
  const auto& mesh = space.mesh();
  for (int tag : options_.outlet_tags)
    if (std::find(mesh.face_tag.begin(), mesh.face_tag.end(), tag) == mesh.face_tag.end())
      throw InputError("transport: outlet tag " + std::to_string(tag) + " has no faces");
  reference_velocity_ = velocity(options_.reference_coefficients);
  assemble();
}

Eigen::VectorXd TransportOperator::velocity(const Eigen::VectorXd& coefficients) const {
  if (coefficients.size() != n_velocity_terms())
    throw InputError("transport: " + std::to_string(coefficients.size()) + " velocity coefficients for " +
                     std::to_string(n_velocity_terms()) + " terms");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(velocity_terms_.front().size());
  for (int i = 0; i < n_velocity_terms(); ++i)
    if (coefficients(i) != 0.0) u += coefficients(i) * velocity_terms_[i];
  return u;
}

void TransportOperator::assemble() {
  const auto& mesh = space_->mesh();
  const int p = space_->degree();
  const int n = space_->n_dofs();
  const int qd = 2 * p + 2;
  const int vdeg = velocity_space_->degree();
  const VelocityTables tables(vdeg, qd);
  const fem::TetRule mean_rule = fem::tet_quadrature(2);
  const VelocityTables mean_tables(vdeg, 2);

  // tau per cell from the reference flow
  tau_.assign(mesh.n_cells(), 0.0);
  if (options_.supg) {
    for (int c = 0; c < mesh.n_cells(); ++c) {
      const fem::CellGeometry g = fem::cell_geometry(mesh, c);
      const Eigen::Vector3d u = cell_mean_velocity(*velocity_space_, mean_tables, mean_rule, g, c, reference_velocity_);
      tau_[c] = supg_tau(u.norm(), streamline_length(g, u, p), options_.reference_diffusivity_m2_s);
    }
  }

  affine_.mass = fem::assemble_mass(*space_, fem::TagCoefficient(1.0));        // (1)
  diffusion_ = fem::assemble_stiffness(*space_, fem::TagCoefficient(1.0));  // (5)
  volume_m3_ = (affine_.mass * Eigen::VectorXd::Ones(n)).sum();

  const std::vector<double>& tau = tau_;
  const Eigen::VectorXd& us = reference_velocity_;
  const fem::FESpace& vspace = *velocity_space_;

  if (options_.supg) {
    // (1) SUPG mass (phi_j, tau u_s.grad phi_i)
    affine_.supg_mass = fem::assemble_cell_matrix(
        *space_, *space_, qd,
        [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
          const int c = v.cell();
          if (tau[c] == 0.0) return;
          CellFlow ref;
          evaluate_flow(vspace, tables, v.geometry(), c, us, ref);
          for (int q = 0; q < v.n_points(); ++q) {
            const Eigen::VectorXd streamline = v.gradients(q) * ref.u[q];
            local.noalias() += (tau[c] * v.jxw(q)) * streamline * v.shape_values(q).transpose();
          }
        });
    // (6) SUPG diffusion -(Lap phi_j, tau u_s.grad phi_i), P2 only
    if (p == 2) {
      supg_diffusion_ = fem::assemble_cell_matrix(
          *space_, *space_, qd, [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
            const int c = v.cell();
            if (tau[c] == 0.0) return;
            CellFlow ref;
            evaluate_flow(vspace, tables, v.geometry(), c, us, ref);
            const Eigen::VectorXd lap = shape_laplacians(2, v.geometry());
            for (int q = 0; q < v.n_points(); ++q) {
              const Eigen::VectorXd streamline = v.gradients(q) * ref.u[q];
              local.noalias() -= (tau[c] * v.jxw(q)) * streamline * lap.transpose();
            }
          });
    }
  }
  if (affine_.supg_mass.rows() == 0) affine_.supg_mass.resize(n, n);
  if (supg_diffusion_.rows() == 0) supg_diffusion_.resize(n, n);

  // Outlet faces: outward normals and velocity tables on the face rule.
  const FaceAdjacency adjacency(mesh);
  std::vector<int> outlet_faces;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (std::find(options_.outlet_tags.begin(), options_.outlet_tags.end(), mesh.face_tag[f]) ==
        options_.outlet_tags.end())
      continue;
    if (!adjacency.is_boundary(f))
      throw InputError("transport: outlet tag " + std::to_string(mesh.face_tag[f]) +
                       " has internal faces; the outlet must be on the outer boundary");
    outlet_faces.push_back(f);
  }
  const fem::TriangleRule face_rule = fem::triangle_quadrature(qd);
  std::vector<fem::ShapeValues> face_velocity_values;
  for (const auto& xi : face_rule.points) face_velocity_values.push_back(fem::triangle_shape_values(vdeg, xi));

  affine_.advection.clear();
  affine_.divergence.clear();
  affine_.supg_advection.clear();
  affine_.outflow.clear();
  const int nv = vspace.n_dofs();
  for (const Eigen::VectorXd& ui : velocity_terms_) {
    // (2) conservative advection, cell part -(phi_j, u_i.grad phi_i)
    fem::TripletSink sink;
    fem::assemble_cell_matrix(
        *space_, *space_, qd,
        [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
          CellFlow flow;
          evaluate_flow(vspace, tables, v.geometry(), v.cell(), ui, flow);
          for (int q = 0; q < v.n_points(); ++q) {
            const Eigen::VectorXd streamline = v.gradients(q) * flow.u[q];
            local.noalias() -= v.jxw(q) * streamline * v.shape_values(q).transpose();
          }
        },
        sink);
    // (2) outlet part <(u_i.n) phi_j, phi_i>_out, and q_i
    Eigen::VectorXd q_i = Eigen::VectorXd::Zero(n);
    fem::FaceValues fv(*space_, qd);
    for (int f : outlet_faces) {
      fv.reinit(f);
      const Eigen::Vector3d normal = adjacency.orientation_out_of(f, std::nullopt) * fv.normal();
      const auto vdofs = vspace.face_dofs(f);
      const auto dofs = fv.dofs();
      Eigen::MatrixXd local = Eigen::MatrixXd::Zero(fv.n_dofs(), fv.n_dofs());
      for (int q = 0; q < fv.n_points(); ++q) {
        Eigen::Vector3d u = Eigen::Vector3d::Zero();
        for (int a = 0; a < static_cast<int>(vdofs.size()); ++a)
          u += face_velocity_values[q](a) *
               Eigen::Vector3d(ui(vdofs[a]), ui(nv + vdofs[a]), ui(2 * nv + vdofs[a]));
        const double un = u.dot(normal) * fv.jxw(q);
        local.noalias() += un * fv.shape_values(q) * fv.shape_values(q).transpose();
        for (int j = 0; j < fv.n_dofs(); ++j) q_i(dofs[j]) += un * fv.shape(q, j);
      }
      sink.add_local(dofs, dofs, local);
    }
    affine_.advection.push_back(sink.to_matrix(n, n));
    affine_.outflow.push_back(std::move(q_i));

    // (3) divergence ((div u_i) phi_j, phi_i)
    affine_.divergence.push_back(fem::assemble_cell_matrix(
        *space_, *space_, qd, [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
          CellFlow flow;
          evaluate_flow(vspace, tables, v.geometry(), v.cell(), ui, flow);
          for (int q = 0; q < v.n_points(); ++q)
            local.noalias() += (flow.div[q] * v.jxw(q)) * v.shape_values(q) * v.shape_values(q).transpose();
        }));

    // (4) SUPG streamline (u_i.grad phi_j, tau u_s.grad phi_i)
    if (options_.supg) {
      affine_.supg_advection.push_back(fem::assemble_cell_matrix(
          *space_, *space_, qd, [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
            const int c = v.cell();
            if (tau[c] == 0.0) return;
            CellFlow flow, ref;
            evaluate_flow(vspace, tables, v.geometry(), c, ui, flow);
            evaluate_flow(vspace, tables, v.geometry(), c, us, ref);
            for (int q = 0; q < v.n_points(); ++q) {
              const Eigen::VectorXd test = v.gradients(q) * ref.u[q];
              const Eigen::VectorXd trial = v.gradients(q) * flow.u[q];
              local.noalias() += (tau[c] * v.jxw(q)) * test * trial.transpose();
            }
          }));
    } else {
      affine_.supg_advection.emplace_back(n, n);
    }
  }
  affine_.diffusion = diffusion_ + supg_diffusion_;
}

Eigen::VectorXd TransportOperator::galerkin_load(const fem::ScalarFunction& f, const std::vector<int>& region_tags,
                                                 int quadrature_degree,
                                                 const std::optional<fem::SupportBall>& support) const {
  const int qd = quadrature_degree >= 0 ? quadrature_degree : 2 * space_->degree() + 2;
  return fem::assemble_load(*space_, f, region_tags, qd, support);
}

Eigen::VectorXd TransportOperator::load(const fem::ScalarFunction& f, const std::vector<int>& region_tags,
                                        int quadrature_degree, const std::optional<fem::SupportBall>& support) const {
  const int qd = quadrature_degree >= 0 ? quadrature_degree : 2 * space_->degree() + 2;
  if (!options_.supg) return fem::assemble_load(*space_, f, region_tags, qd, support);
  const VelocityTables tables(velocity_space_->degree(), qd);
  const std::vector<double>& tau = tau_;
  const Eigen::VectorXd& us = reference_velocity_;
  const fem::FESpace& vspace = *velocity_space_;
  return fem::assemble_cell_vector(
      *space_, qd,
      [&](const fem::CellValues& v, Eigen::VectorXd& local) {
        const int c = v.cell();
        CellFlow ref;
        if (tau[c] != 0.0) evaluate_flow(vspace, tables, v.geometry(), c, us, ref);
        for (int q = 0; q < v.n_points(); ++q) {
          const double fq = f(v.point(q)) * v.jxw(q);
          if (fq == 0.0) continue;
          local += fq * v.shape_values(q);
          if (tau[c] != 0.0) local += (fq * tau[c]) * (v.gradients(q) * ref.u[q]);
        }
      },
      region_tags, support);
}

Eigen::VectorXd TransportOperator::boundary_load(const std::vector<int>& face_tags,
                                                 const fem::ScalarFunction& g) const {
  return fem::assemble_boundary_load(*space_, face_tags, g, 2 * space_->degree() + 2);
}

double TransportOperator::integral(const Eigen::VectorXd& c) const {
  if (c.size() != n_dofs())
    throw InputError("transport: field has " + std::to_string(c.size()) + " entries, expected " +
                     std::to_string(n_dofs()));
  return (affine_.mass * c).sum();
}

std::vector<double> TransportOperator::cell_length_m(const Eigen::VectorXd& coefficients) const {
  const auto& mesh = space_->mesh();
  const Eigen::VectorXd u = velocity(coefficients);
  const fem::TetRule mean_rule = fem::tet_quadrature(2);
  const VelocityTables mean_tables(velocity_space_->degree(), 2);
  std::vector<double> h(mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const fem::CellGeometry g = fem::cell_geometry(mesh, c);
    h[c] = streamline_length(g, cell_mean_velocity(*velocity_space_, mean_tables, mean_rule, g, c, u),
                             space_->degree());
  }
  return h;
}

PecletSummary TransportOperator::peclet(const Eigen::VectorXd& coefficients, double diffusivity_m2_s) const {
  if (!(diffusivity_m2_s > 0.0))
    throw InputError("transport: Peclet numbers need D > 0, got " + std::to_string(diffusivity_m2_s));
  const auto& mesh = space_->mesh();
  const Eigen::VectorXd u = velocity(coefficients);
  const fem::TetRule mean_rule = fem::tet_quadrature(2);
  const VelocityTables mean_tables(velocity_space_->degree(), 2);
  PecletSummary s;
  double volume = 0.0, above = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const fem::CellGeometry g = fem::cell_geometry(mesh, c);
    const Eigen::Vector3d uc = cell_mean_velocity(*velocity_space_, mean_tables, mean_rule, g, c, u);
    const double pe = uc.norm() * streamline_length(g, uc, space_->degree()) / (2.0 * diffusivity_m2_s);
    const double vol = std::abs(g.det) / 6.0;
    s.max = std::max(s.max, pe);
    s.mean += pe * vol;
    volume += vol;
    if (pe > 1.0) above += vol;
  }
  s.mean /= volume;
  s.fraction_above_1 = above / volume;
  return s;
}

}  // namespace aqueous::physics
