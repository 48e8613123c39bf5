// Norms, errors and integrals of FE fields and functions by cell/face quadrature.
#include "aqueous/fem/norms.hpp"

#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/cell_values.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace aqueous::fem {
namespace {

/// Sum over the cells of region_tags (all if empty) of sum_q JxW * integrand(values, q).
double cell_sum(const FESpace& space, int quadrature_degree, const std::vector<int>& region_tags,
                const std::function<double(const CellValues&, int)>& integrand) {
  // One scalar per cell via the generic vector loop would cost n_dofs memory per
  // thread; a direct reduction is simpler.
  const auto& mesh = space.mesh();
  const CellValues prototype(space, quadrature_degree);
  double total = 0.0;
  const int nc = mesh.n_cells();
#pragma omp parallel reduction(+ : total)
  {
    CellValues values = prototype;
#pragma omp for schedule(static)
    for (int c = 0; c < nc; ++c) {
      if (!region_tags.empty() && std::find(region_tags.begin(), region_tags.end(), mesh.cell_region[c]) == region_tags.end())
        continue;
      values.reinit(c);
      for (int q = 0; q < values.n_points(); ++q) total += values.jxw(q) * integrand(values, q);
    }
  }
  return total;
}

double face_sum(const FESpace& space, int quadrature_degree, int face_tag,
                const std::function<double(const FaceValues&, int)>& integrand) {
  const auto& mesh = space.mesh();
  FaceValues values(space, quadrature_degree);
  double total = 0.0;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (mesh.face_tag[f] != face_tag) continue;
    values.reinit(f);
    for (int q = 0; q < values.n_points(); ++q) total += values.jxw(q) * integrand(values, q);
  }
  return total;
}

int error_degree(const FESpace& space, int requested) { return requested >= 0 ? requested : 2 * space.degree() + 3; }

}  // namespace

double l2_norm(const FESpace& space, const Eigen::VectorXd& u) {
  return std::sqrt(cell_sum(space, 2 * space.degree(), {}, [&](const CellValues& v, int q) {
    const double uq = v.value(u, q);
    return uq * uq;
  }));
}

double h1_seminorm(const FESpace& space, const Eigen::VectorXd& u) {
  return std::sqrt(cell_sum(space, 2 * (space.degree() - 1), {},
                            [&](const CellValues& v, int q) { return v.gradient(u, q).squaredNorm(); }));
}

double l2_error(const FESpace& space, const Eigen::VectorXd& u, const ScalarFunction& exact, int quadrature_degree) {
  return std::sqrt(cell_sum(space, error_degree(space, quadrature_degree), {}, [&](const CellValues& v, int q) {
    const double e = v.value(u, q) - exact(v.point(q));
    return e * e;
  }));
}

double h1_seminorm_error(const FESpace& space, const Eigen::VectorXd& u, const VectorFunction& exact_gradient,
                         int quadrature_degree) {
  return std::sqrt(cell_sum(space, error_degree(space, quadrature_degree), {}, [&](const CellValues& v, int q) {
    return (v.gradient(u, q) - exact_gradient(v.point(q))).squaredNorm();
  }));
}

double integrate(const FESpace& space, const Eigen::VectorXd& u, int region_tag) {
  return cell_sum(space, space.degree(), {region_tag}, [&](const CellValues& v, int q) { return v.value(u, q); });
}

double integrate(const FESpace& space, const Eigen::VectorXd& u) {
  return cell_sum(space, space.degree(), {}, [&](const CellValues& v, int q) { return v.value(u, q); });
}

double integrate_boundary(const FESpace& space, const Eigen::VectorXd& u, int face_tag) {
  return face_sum(space, space.degree(), face_tag, [&](const FaceValues& v, int q) { return v.value(u, q); });
}

double integrate_function(const mesh::Mesh& mesh, const ScalarFunction& f, int region_tag, int quadrature_degree) {
  const FESpace p1(mesh, 1);
  return cell_sum(p1, quadrature_degree, {region_tag}, [&](const CellValues& v, int q) { return f(v.point(q)); });
}

double integrate_function_boundary(const mesh::Mesh& mesh, const ScalarFunction& f, int face_tag,
                                   int quadrature_degree) {
  const FESpace p1(mesh, 1);
  return face_sum(p1, quadrature_degree, face_tag, [&](const FaceValues& v, int q) { return f(v.point(q)); });
}

double volume(const mesh::Mesh& mesh, int region_tag) {
  return integrate_function(mesh, [](const Eigen::Vector3d&) { return 1.0; }, region_tag, 0);
}

double area(const mesh::Mesh& mesh, int face_tag) {
  return integrate_function_boundary(mesh, [](const Eigen::Vector3d&) { return 1.0; }, face_tag, 0);
}

}  // namespace aqueous::fem
