// Parallel cell loops, face loops and the standard scalar forms (1)-(5) of
// assembly.hpp.
#include "aqueous/fem/assembly.hpp"

#include "aqueous/common/error.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>

#include <omp.h>

namespace aqueous::fem {
namespace {

bool selected(const std::vector<int>& tags, int tag) {
  return tags.empty() || std::find(tags.begin(), tags.end(), tag) != tags.end();
}

std::vector<int> selected_cells(const mesh::Mesh& mesh, const std::vector<int>& region_tags) {
  std::vector<int> cells;
  cells.reserve(mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (selected(region_tags, mesh.cell_region[c])) cells.push_back(c);
  return cells;
}

/// Whether a cell may meet the ball: its bounding sphere (centroid, farthest vertex), which
/// holds every quadrature point, is within reach of the ball.
bool meets(const mesh::Mesh& mesh, int cell, const SupportBall& ball) {
  const auto& v = mesh.cells[cell];
  const Eigen::Vector3d centroid =
      0.25 * (mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]] + mesh.vertices[v[3]]);
  double reach = 0.0;
  for (int k = 0; k < 4; ++k) reach = std::max(reach, (mesh.vertices[v[k]] - centroid).norm());
  return (centroid - ball.centre_m).norm() <= ball.radius_m + reach;
}

/// Per-cell value of a tag coefficient; throws before any parallel loop.
std::vector<double> per_cell(const mesh::Mesh& mesh, const TagCoefficient& coefficient) {
  std::map<int, double> cache;
  std::vector<double> values(mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int tag = mesh.cell_region[c];
    auto it = cache.find(tag);
    if (it == cache.end()) it = cache.emplace(tag, coefficient(tag)).first;
    values[c] = it->second;
  }
  return values;
}

/// Captures the first exception thrown inside a parallel loop.
class ErrorTrap {
public:
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  void capture() {
#pragma omp critical(aqueous_fem_error_trap)
    if (!error_) error_ = std::current_exception();
    failed_ = true;
  }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

private:
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

int default_degree(int requested, int automatic) { return requested >= 0 ? requested : automatic; }

}  // namespace

double TagCoefficient::operator()(int tag) const {
  if (uniform_) return value_;
  const auto it = by_tag_.find(tag);
  if (it == by_tag_.end()) throw InputError("coefficient has no value for tag " + std::to_string(tag));
  return it->second;
}

void TripletSink::add_local(std::span<const int> rows, std::span<const int> cols, const Eigen::MatrixXd& local) {
  assert(local.rows() == static_cast<Eigen::Index>(rows.size()));
  assert(local.cols() == static_cast<Eigen::Index>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j)
    for (std::size_t i = 0; i < rows.size(); ++i)
      triplets_.emplace_back(rows[i] + row_offset_, cols[j] + col_offset_, local(i, j));
}

void TripletSink::append(TripletSink&& other) {
  if (triplets_.empty()) {
    triplets_ = std::move(other.triplets_);
  } else {
    triplets_.insert(triplets_.end(), other.triplets_.begin(), other.triplets_.end());
  }
  other.triplets_.clear();
  other.triplets_.shrink_to_fit();
}

SparseMatrix TripletSink::to_matrix(int n_rows, int n_cols) const {
  SparseMatrix m(n_rows, n_cols);
  m.setFromTriplets(triplets_.begin(), triplets_.end());
  return m;
}

void assemble_cell_matrix(const FESpace& row_space, const FESpace& col_space, int quadrature_degree,
                          const CellMatrixKernel& kernel, TripletSink& sink, const std::vector<int>& region_tags) {
  if (&row_space.mesh() != &col_space.mesh())
    throw InputError("assemble_cell_matrix: test and trial spaces are on different meshes");
  const std::vector<int> cells = selected_cells(row_space.mesh(), region_tags);
  const bool same = &row_space == &col_space;
  const CellValues row_prototype(row_space, quadrature_degree);
  const CellValues col_prototype(col_space, quadrature_degree);
  const long n = static_cast<long>(cells.size());
  ErrorTrap trap;
  // One sink per thread, merged in thread order so the sum is reproducible.
  const int n_threads = omp_get_max_threads();
  std::vector<TripletSink> thread_sinks(n_threads, TripletSink(sink.row_offset(), sink.col_offset()));
#pragma omp parallel num_threads(n_threads)
  {
    CellValues row_values = row_prototype;
    CellValues col_values = col_prototype;
    const CellValues& trial = same ? row_values : col_values;
    TripletSink& thread_sink = thread_sinks[omp_get_thread_num()];
    Eigen::MatrixXd local(row_space.n_cell_dofs(), col_space.n_cell_dofs());
#pragma omp for schedule(static)
    for (long k = 0; k < n; ++k) {
      if (trap.failed()) continue;
      try {
        row_values.reinit(cells[k]);
        if (!same) col_values.reinit(cells[k]);
        local.setZero();
        kernel(row_values, trial, local);
        thread_sink.add_local(row_values.dofs(), trial.dofs(), local);
      } catch (...) {
        trap.capture();
      }
    }
  }
  trap.rethrow();
  for (auto& t : thread_sinks) sink.append(std::move(t));
}

SparseMatrix assemble_cell_matrix(const FESpace& row_space, const FESpace& col_space, int quadrature_degree,
                                  const CellMatrixKernel& kernel, const std::vector<int>& region_tags) {
  TripletSink sink;
  assemble_cell_matrix(row_space, col_space, quadrature_degree, kernel, sink, region_tags);
  return sink.to_matrix(row_space.n_dofs(), col_space.n_dofs());
}

Eigen::VectorXd assemble_cell_vector(const FESpace& space, int quadrature_degree, const CellVectorKernel& kernel,
                                     const std::vector<int>& region_tags, const std::optional<SupportBall>& support) {
  std::vector<int> cells = selected_cells(space.mesh(), region_tags);
  if (support)
    std::erase_if(cells, [&](int c) { return !meets(space.mesh(), c, *support); });
  const CellValues prototype(space, quadrature_degree);
  const long n = static_cast<long>(cells.size());
  ErrorTrap trap;
  const int n_threads = omp_get_max_threads();
  std::vector<Eigen::VectorXd> thread_results(n_threads);
#pragma omp parallel num_threads(n_threads)
  {
    CellValues values = prototype;
    Eigen::VectorXd& thread_result = thread_results[omp_get_thread_num()];
    thread_result = Eigen::VectorXd::Zero(space.n_dofs());
    Eigen::VectorXd local(space.n_cell_dofs());
#pragma omp for schedule(static)
    for (long k = 0; k < n; ++k) {
      if (trap.failed()) continue;
      try {
        values.reinit(cells[k]);
        local.setZero();
        kernel(values, local);
        const auto dofs = values.dofs();
        for (int i = 0; i < values.n_dofs(); ++i) thread_result(dofs[i]) += local(i);
      } catch (...) {
        trap.capture();
      }
    }
  }
  trap.rethrow();
  Eigen::VectorXd result = Eigen::VectorXd::Zero(space.n_dofs());
  for (const auto& t : thread_results) result += t;  // thread order: reproducible
  return result;
}

void assemble_face_matrix(const FESpace& space, const std::vector<int>& face_tags, int quadrature_degree,
                          const FaceMatrixKernel& kernel, TripletSink& sink) {
  // Serial: boundary faces are few compared with cells.
  const auto& mesh = space.mesh();
  FaceValues values(space, quadrature_degree);
  Eigen::MatrixXd local(space.n_face_dofs(), space.n_face_dofs());
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (std::find(face_tags.begin(), face_tags.end(), mesh.face_tag[f]) == face_tags.end()) continue;
    values.reinit(f);
    local.setZero();
    kernel(values, local);
    sink.add_local(values.dofs(), values.dofs(), local);
  }
}

Eigen::VectorXd assemble_face_vector(const FESpace& space, const std::vector<int>& face_tags, int quadrature_degree,
                                     const FaceVectorKernel& kernel) {
  const auto& mesh = space.mesh();
  FaceValues values(space, quadrature_degree);
  Eigen::VectorXd result = Eigen::VectorXd::Zero(space.n_dofs());
  Eigen::VectorXd local(space.n_face_dofs());
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (std::find(face_tags.begin(), face_tags.end(), mesh.face_tag[f]) == face_tags.end()) continue;
    values.reinit(f);
    local.setZero();
    kernel(values, local);
    const auto dofs = values.dofs();
    for (int i = 0; i < values.n_dofs(); ++i) result(dofs[i]) += local(i);
  }
  return result;
}

SparseMatrix assemble_stiffness(const FESpace& space, const TagCoefficient& k) {
  const std::vector<double> k_cell = per_cell(space.mesh(), k);
  const int p = space.degree();
  return assemble_cell_matrix(space, space, 2 * (p - 1), [&](const CellValues& v, const CellValues&, Eigen::MatrixXd& local) {
    const double kc = k_cell[v.cell()];
    for (int q = 0; q < v.n_points(); ++q)  // (1) k grad u . grad v * dx
      local.noalias() += (kc * v.jxw(q)) * v.gradients(q) * v.gradients(q).transpose();
  });
}

SparseMatrix assemble_mass(const FESpace& space, const TagCoefficient& c) {
  const std::vector<double> c_cell = per_cell(space.mesh(), c);
  const int p = space.degree();
  return assemble_cell_matrix(space, space, 2 * p, [&](const CellValues& v, const CellValues&, Eigen::MatrixXd& local) {
    const double cc = c_cell[v.cell()];
    for (int q = 0; q < v.n_points(); ++q)  // (2) c u v * dx
      local.noalias() += (cc * v.jxw(q)) * v.shape_values(q) * v.shape_values(q).transpose();
  });
}

Eigen::VectorXd assemble_load(const FESpace& space, const ScalarFunction& f, const std::vector<int>& region_tags,
                              int quadrature_degree, const std::optional<SupportBall>& support) {
  const int degree = default_degree(quadrature_degree, 2 * space.degree() + 1);
  return assemble_cell_vector(
      space, degree,
      [&](const CellValues& v, Eigen::VectorXd& local) {
        for (int q = 0; q < v.n_points(); ++q)  // (3) f v * dx
          local += (f(v.point(q)) * v.jxw(q)) * v.shape_values(q);
      },
      region_tags, support);
}

SparseMatrix assemble_boundary_mass(const FESpace& space, const std::vector<int>& face_tags,
                                    const TagCoefficient& alpha) {
  std::map<int, double> alpha_tag;
  for (int tag : face_tags) alpha_tag[tag] = alpha(tag);  // throws before the loop
  TripletSink sink;
  assemble_face_matrix(space, face_tags, 2 * space.degree(), [&](const FaceValues& v, Eigen::MatrixXd& local) {
    const double a = alpha_tag.at(space.mesh().face_tag[v.face()]);
    for (int q = 0; q < v.n_points(); ++q)  // (4) alpha u v * ds
      local.noalias() += (a * v.jxw(q)) * v.shape_values(q) * v.shape_values(q).transpose();
  }, sink);
  return sink.to_matrix(space.n_dofs(), space.n_dofs());
}

Eigen::VectorXd assemble_boundary_load(const FESpace& space, const std::vector<int>& face_tags,
                                       const ScalarFunction& g, int quadrature_degree) {
  const int degree = default_degree(quadrature_degree, 2 * space.degree() + 1);
  return assemble_face_vector(space, face_tags, degree, [&](const FaceValues& v, Eigen::VectorXd& local) {
    for (int q = 0; q < v.n_points(); ++q)  // (5) g v * ds
      local += (g(v.point(q)) * v.jxw(q)) * v.shape_values(q);
  });
}

}  // namespace aqueous::fem
