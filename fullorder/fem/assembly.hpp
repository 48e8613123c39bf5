#pragma once
// Assembly of scalar finite-element forms into sparse matrices and vectors.
//
// Generic layer: a kernel computes the local matrix/vector of one cell (or
// face) from CellValues/FaceValues; the loop runs over cells in parallel
// (OpenMP, one TripletSink and one CellValues per thread) and scatters into
// a triplet sink, so the matrix backend can change. A vector-valued (e.g.
// Stokes) operator is assembled block by block into one sink with row/column
// offsets.
//
// Ready-made forms (k, c, alpha piecewise constant per tag):
//   (1) stiffness       a(u,v) = int_Omega k grad u . grad v dx
//   (2) mass            m(u,v) = int_Omega c u v dx
//   (3) load            l(v)   = int_Omega' f v dx         (Omega' = chosen regions)
//   (4) Robin mass      r(u,v) = int_Gamma alpha u v ds    (Gamma = chosen face tags)
//   (5) Neumann load    n(v)   = int_Gamma g v ds
// Quadrature degrees default to the exact degree for constant coefficients:
// 2(p-1) for (1), 2p for (2) and (4), and 2p+1 for (3) and (5) with general f, g.
#include "aqueous/fem/cell_values.hpp"
#include "aqueous/fem/fe_space.hpp"

#include <Eigen/SparseCore>

#include <functional>
#include <map>
#include <optional>
#include <span>
#include <vector>

namespace aqueous::fem {

using SparseMatrix = Eigen::SparseMatrix<double>;  ///< column-major, int indices

/// A piecewise-constant coefficient: one value per region (or face) tag, or
/// one value everywhere.
class TagCoefficient {
public:
  /// The same value on every tag (implicit, so a double can be passed).
  TagCoefficient(double value) : uniform_(true), value_(value) {}  // NOLINT(google-explicit-constructor)
  /// One value per tag; a tag not listed is an error at assembly time.
  explicit TagCoefficient(std::map<int, double> by_tag) : by_tag_(std::move(by_tag)) {}
  /// Value on tag.
  /// @throws InputError naming the tag if it has no value
  double operator()(int tag) const;

private:
  bool uniform_ = false;
  double value_ = 0.0;
  std::map<int, double> by_tag_;
};

/// Destination of assembled entries: (row + row_offset, col + col_offset, value).
/// Duplicates are summed when the matrix is built.
class TripletSink {
public:
  explicit TripletSink(int row_offset = 0, int col_offset = 0) : row_offset_(row_offset), col_offset_(col_offset) {}
  void add(int row, int col, double value) { triplets_.emplace_back(row + row_offset_, col + col_offset_, value); }
  /// Adds local(i, j) at (rows[i], cols[j]).
  void add_local(std::span<const int> rows, std::span<const int> cols, const Eigen::MatrixXd& local);
  /// Moves the entries of other (offsets already applied) into this sink.
  void append(TripletSink&& other);
  std::size_t size() const { return triplets_.size(); }
  int row_offset() const { return row_offset_; }
  int col_offset() const { return col_offset_; }
  const std::vector<Eigen::Triplet<double>>& triplets() const { return triplets_; }
  /// Builds an n_rows x n_cols matrix, summing duplicates.
  SparseMatrix to_matrix(int n_rows, int n_cols) const;

private:
  int row_offset_, col_offset_;
  std::vector<Eigen::Triplet<double>> triplets_;
};

/// Local matrix of one cell: local(i, j) couples test function i of row_values
/// with trial function j of col_values; local arrives zeroed and sized.
/// Called concurrently from several threads: must not modify shared state.
using CellMatrixKernel = std::function<void(const CellValues& row_values, const CellValues& col_values,
                                            Eigen::MatrixXd& local)>;
/// Local vector of one cell (zeroed, size n_dofs). Called concurrently.
using CellVectorKernel = std::function<void(const CellValues& values, Eigen::VectorXd& local)>;
/// Local matrix of one face (zeroed, n_face_dofs square).
using FaceMatrixKernel = std::function<void(const FaceValues& values, Eigen::MatrixXd& local)>;
/// Local vector of one face (zeroed, size n_face_dofs).
using FaceVectorKernel = std::function<void(const FaceValues& values, Eigen::VectorXd& local)>;

/// Runs kernel on every cell whose region is in region_tags (all cells if
/// empty), in parallel, and adds the local matrices to sink.
/// @param[in] row_space, col_space  test and trial spaces on the same mesh
///            (may be the same object; then one CellValues serves both)
/// @param[in] quadrature_degree     exactness of the cell rule
/// @throws whatever the kernel throws (rethrown after the parallel loop)
void assemble_cell_matrix(const FESpace& row_space, const FESpace& col_space, int quadrature_degree,
                          const CellMatrixKernel& kernel, TripletSink& sink,
                          const std::vector<int>& region_tags = {});
/// Same, returning the row_space.n_dofs() x col_space.n_dofs() matrix.
SparseMatrix assemble_cell_matrix(const FESpace& row_space, const FESpace& col_space, int quadrature_degree,
                                  const CellMatrixKernel& kernel, const std::vector<int>& region_tags = {});
/// Vector of size space.n_dofs() summed over cells in region_tags (all if empty) that meet
/// support (all if none).
Eigen::VectorXd assemble_cell_vector(const FESpace& space, int quadrature_degree, const CellVectorKernel& kernel,
                                     const std::vector<int>& region_tags = {},
                                     const std::optional<SupportBall>& support = std::nullopt);
/// Adds the face matrices of every mesh face whose tag is in face_tags (none if
/// empty). Serial: boundary faces are few compared with cells.
void assemble_face_matrix(const FESpace& space, const std::vector<int>& face_tags, int quadrature_degree,
                          const FaceMatrixKernel& kernel, TripletSink& sink);
/// Vector of size space.n_dofs() summed over the faces whose tag is in face_tags.
Eigen::VectorXd assemble_face_vector(const FESpace& space, const std::vector<int>& face_tags, int quadrature_degree,
                                     const FaceVectorKernel& kernel);

/// (1) Stiffness matrix int k grad u . grad v [k * m].
/// @param[in] k  conductivity/diffusivity per region tag
/// @throws InputError if a region of the mesh has no value of k
SparseMatrix assemble_stiffness(const FESpace& space, const TagCoefficient& k);
/// (2) Mass matrix int c u v [c * m^3].
SparseMatrix assemble_mass(const FESpace& space, const TagCoefficient& c);
/// (3) Load vector int f v over the cells of region_tags (all cells if empty).
/// f is called concurrently from several threads (it must be thread-safe).
/// @param[in] quadrature_degree  -1: 2p+1
/// @param[in] support  f vanishes outside it (cells beyond it are skipped)
Eigen::VectorXd assemble_load(const FESpace& space, const ScalarFunction& f, const std::vector<int>& region_tags = {},
                              int quadrature_degree = -1, const std::optional<SupportBall>& support = std::nullopt);
/// (4) Robin/boundary mass int_Gamma alpha u v over faces with a tag in face_tags.
/// @param[in] alpha  per face tag (or one value)
SparseMatrix assemble_boundary_mass(const FESpace& space, const std::vector<int>& face_tags,
                                    const TagCoefficient& alpha);
/// (5) Neumann/boundary load int_Gamma g v over faces with a tag in face_tags.
/// @param[in] quadrature_degree  -1: 2p+1
Eigen::VectorXd assemble_boundary_load(const FESpace& space, const std::vector<int>& face_tags,
                                       const ScalarFunction& g, int quadrature_degree = -1);

}  // namespace aqueous::fem
