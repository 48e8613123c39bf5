// Steady advected heat (k grad T, grad v) + (rho c_p u.grad T, v) = 0 and its
// Picard coupling with the Stokes flow, see heat_advection.hpp.
#include "aqueous/physics/heat_advection.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/cell_values.hpp"
#include "aqueous/fem/dirichlet.hpp"
#include "aqueous/fem/lagrange.hpp"
#include "aqueous/la/anderson.hpp"
#include "aqueous/la/sparse_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

namespace aqueous::physics {
namespace {

using Matrix = Eigen::SparseMatrix<double>;
constexpr int kAdvectionQuadrature = 5;  // P2 velocity x grad P2 x P2 test

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

AdvectedHeatParams eye_heat_params(const mesh::Mesh& mesh, const scenario::ThermalParams& thermal,
                                   double density_kg_m3) {
  AdvectedHeatParams p;
  p.conductivity_W_m_K = thermal.conductivity_W_m_K;
  p.density_kg_m3 = density_kg_m3;
  p.heat_capacity_J_kg_K = thermal.heat_capacity_J_kg_K;
  p.walls.push_back({{mesh.boundary_tag("iris"), mesh.boundary_tag("lens"), mesh.boundary_tag("ciliary_inlet"),
                      mesh.boundary_tag("tm_outlet")},
                     thermal.wall_temperature_K});
  p.walls.push_back({{mesh.boundary_tag("cornea")}, thermal.cornea_temperature_K});  // wins on shared dofs (A8)
  return p;
}

AdvectedHeatProblem::~AdvectedHeatProblem() = default;
AdvectedHeatProblem::AdvectedHeatProblem(AdvectedHeatProblem&&) noexcept = default;
AdvectedHeatProblem& AdvectedHeatProblem::operator=(AdvectedHeatProblem&&) noexcept = default;

AdvectedHeatProblem::AdvectedHeatProblem(const fem::FESpace& space, AdvectedHeatParams params, la::GmresOptions gmres)
    : space_(&space), params_(std::move(params)), gmres_(gmres) {
  if (!(params_.conductivity_W_m_K > 0.0))
    throw InputError("heat advection: conductivity must be positive (got " + num(params_.conductivity_W_m_K) + " W/m/K)");
  if (!(params_.density_kg_m3 > 0.0))
    throw InputError("heat advection: density must be positive (got " + num(params_.density_kg_m3) + " kg/m^3)");
  if (!(params_.heat_capacity_J_kg_K > 0.0))
    throw InputError("heat advection: heat capacity (thermal.heat_capacity_J_kg_K) must be positive (got " +
                     num(params_.heat_capacity_J_kg_K) + " J/kg/K)");
  if (params_.walls.empty()) throw InputError("heat advection: no Dirichlet wall");
  const auto& mesh = space.mesh();

  // Dirichlet values in order: later walls overwrite shared dofs.
  dirichlet_values_ = Eigen::VectorXd::Zero(space.n_dofs());
  std::vector<int> all_tags;
  wall_min_K_ = params_.walls.front().temperature_K;
  wall_max_K_ = wall_min_K_;
  for (const auto& wall : params_.walls) {
    for (int tag : wall.face_tags) {
      if (std::find(mesh.face_tag.begin(), mesh.face_tag.end(), tag) == mesh.face_tag.end())
        throw InputError("heat advection: wall tag " + std::to_string(tag) + " has no faces");
      all_tags.push_back(tag);
    }
    for (int d : fem::dirichlet_dofs(space, wall.face_tags)) dirichlet_values_[d] = wall.temperature_K;
    wall_min_K_ = std::min(wall_min_K_, wall.temperature_K);
    wall_max_K_ = std::max(wall_max_K_, wall.temperature_K);
  }
  fixed_dofs_ = fem::dirichlet_dofs(space, all_tags);

  // (1) conduction: (k grad T, grad v), one conductivity over every region (A9)
  K_ = fem::assemble_stiffness(space, fem::TagCoefficient(params_.conductivity_W_m_K));
  Matrix K_elim = K_;
  conduction_rhs_ = Eigen::VectorXd::Zero(space.n_dofs());
  fem::apply_dirichlet(K_elim, conduction_rhs_, fixed_dofs_, dirichlet_values_);
  conduction_solver_ = std::make_unique<la::SpdSolver>(K_elim);
}

Eigen::VectorXd AdvectedHeatProblem::solve_conduction() const { return conduction_solver_->solve(conduction_rhs_); }

Matrix AdvectedHeatProblem::advection_matrix(const fem::FESpace& V, const Eigen::VectorXd& u) const {
  // (2) rho c_p (u_h . grad phi_j, phi_i)
  const double rho_cp = params_.density_kg_m3 * params_.heat_capacity_J_kg_K;
  const int n2 = V.n_dofs();
  const fem::CellValues probe(*space_, kAdvectionQuadrature);
  std::vector<fem::ShapeValues> u_shape;  // velocity shape functions at the rule's points
  for (int q = 0; q < probe.n_points(); ++q) u_shape.push_back(fem::tet_shape_values(V.degree(), probe.rule().points[q]));
  return fem::assemble_cell_matrix(
      *space_, *space_, kAdvectionQuadrature,
      [&](const fem::CellValues& v, const fem::CellValues&, Eigen::MatrixXd& local) {
        const auto udofs = V.cell_dofs(v.cell());
        for (int q = 0; q < v.n_points(); ++q) {
          Eigen::Vector3d uq = Eigen::Vector3d::Zero();
          for (int a = 0; a < static_cast<int>(udofs.size()); ++a)
            for (int i = 0; i < 3; ++i) uq(i) += u_shape[q](a) * u(i * n2 + udofs[a]);
          local.noalias() += (rho_cp * v.jxw(q)) * v.shape_values(q) * (v.gradients(q) * uq).transpose();
        }
      });
}

AdvectedHeatSolution AdvectedHeatProblem::solve(const fem::FESpace& V, const Eigen::VectorXd& u,
                                                const Eigen::VectorXd& initial_guess) const {
  const auto& mesh = space_->mesh();
  if (&V.mesh() != &mesh) throw InputError("heat advection: the velocity is on another mesh");
  if (u.size() != 3 * V.n_dofs())
    throw InputError("heat advection: velocity has " + std::to_string(u.size()) + " values for 3 x " +
                     std::to_string(V.n_dofs()) + " dofs");
  // Unknown theta = T - T_min over the walls: K and C annihilate constants, so the
  // shift changes nothing but the scale of the right-hand side, which is then set by
  // the wall temperature differences (the GMRES tolerance is relative to it).
  Eigen::VectorXd g = dirichlet_values_;
  for (int d : fixed_dofs_) g[d] -= wall_min_K_;
  Matrix A = K_ + advection_matrix(V, u);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(space_->n_dofs());
  fem::apply_dirichlet(A, b, fixed_dofs_, g);

  Eigen::VectorXd x = (initial_guess.size() == b.size() ? initial_guess : solve_conduction()).array() - wall_min_K_;
  for (int d : fixed_dofs_) x[d] = g[d];
  // Correction from x: A dx = r0 (zero on the Dirichlet rows, and GMRES stays in that subspace).
  // The reference is the lifted load on the free rows: the Dirichlet rows of b carry
  // the wall values on a unit diagonal, a scale unrelated to the conduction rows.
  const Eigen::VectorXd r0 = b - A * x;
  Eigen::VectorXd b_free = b;
  for (int d : fixed_dofs_) b_free[d] = 0.0;
  const double b_norm = b_free.norm();
  la::GmresResult r;
  r.relative_residual = b_norm > 0.0 ? r0.norm() / b_norm : 0.0;
  if (r.relative_residual > gmres_.relative_tolerance) {
    la::GmresOptions o = gmres_;
    o.relative_tolerance = gmres_.relative_tolerance * b_norm / r0.norm();
    const la::SpdSolver* K = conduction_solver_.get();
    r = la::gmres([&](const Eigen::VectorXd& y) -> Eigen::VectorXd { return A * y; },
                  [K](const Eigen::VectorXd& y) { return K->solve(y); }, r0, {}, o);
    x += r.x;
    r.relative_residual = (b - A * x).norm() / b_norm;
  }
  x.array() += wall_min_K_;
  AdvectedHeatSolution s;
  s.gmres_iterations = r.iterations;
  s.relative_residual = r.relative_residual;
  s.overshoot_K = std::max({0.0, x.maxCoeff() - wall_max_K_, wall_min_K_ - x.minCoeff()});
  s.temperature_K = std::move(x);

  // cell Peclet number max|u_h(nodes)| h / (2 alpha)
  const double alpha = params_.diffusivity_m2_s();
  const int n2 = V.n_dofs();
  for (int c = 0; c < mesh.n_cells(); ++c) {
    double h2 = 0.0, u2 = 0.0;
    for (const auto& e : fem::kTetEdges)
      h2 = std::max(h2, (mesh.vertices[mesh.cells[c][e[0]]] - mesh.vertices[mesh.cells[c][e[1]]]).squaredNorm());
    for (int d : V.cell_dofs(c))
      u2 = std::max(u2, u(d) * u(d) + u(n2 + d) * u(n2 + d) + u(2 * n2 + d) * u(2 * n2 + d));
    s.max_cell_peclet = std::max(s.max_cell_peclet, std::sqrt(u2 * h2) / (2.0 * alpha));
  }
  return s;
}

CoupledHeatFlowSolution solve_flow_with_heat_advection(const StokesProblem& flow, const AdvectedHeatProblem& heat,
                                                       FlowForcing forcing, const FlowSolution* start,
                                                       const CoupledHeatFlowOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (&heat.space().mesh() != &flow.velocity_space().mesh())
    throw InputError("heat advection: the heat and flow problems are on different meshes");
  CoupledHeatFlowSolution out;
  // Fixed point T = G(T) = heat(Stokes(T)), with Anderson mixing of depth m over the
  // last differences (Walker & Ni 2011): x_(k+1) = g_k - dG gamma, gamma = argmin ||f_k - dF gamma||,
  // f = g - x; m = 0 is the plain Picard x_(k+1) = g_k.
  Eigen::VectorXd x = heat.solve_conduction();  // T_0: eq. (3)
  forcing.temperature = {&heat.space(), x};
  out.flow = start ? *start : flow.solve(forcing);  // u_0 = Stokes(T_0)
  la::AndersonMixer mixer(options.anderson_depth);
  for (int k = 1;; ++k) {
    out.heat = heat.solve(flow.velocity_space(), out.flow.velocity_m_s, x);  // G(x_k) = heat(Stokes(x_k))
    out.gmres_iterations_total += out.heat.gmres_iterations;
    x = mixer.next(x, out.heat.temperature_K);
    forcing.temperature = {&heat.space(), x};
    FlowSolution next = flow.solve(forcing);  // u_k = Stokes(x_k), same factorisation
    const double norm = next.velocity_m_s.norm();
    const double change = norm > 0.0 ? (next.velocity_m_s - out.flow.velocity_m_s).norm() / norm : 0.0;
    out.history.push_back(change);
    out.flow = std::move(next);
    if (change <= options.relative_tolerance) break;
    if (k == options.max_iterations) {
      std::ostringstream os;
      os << "heat-advection Picard iteration did not converge in " << k << " iterations: relative velocity change "
         << change << " reached, " << options.relative_tolerance << " requested";
      throw SolverError(os.str());
    }
  }
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace aqueous::physics
