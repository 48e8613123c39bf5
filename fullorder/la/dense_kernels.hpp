#pragma once
// Dense products of the reduced models' online phase: C = A B, C = triu(R) B, and the
// gathered combination y = sum_m w_m X(:, j_m) of a few columns of a wide matrix.
//
// They are most of a reduced-model query (the residual and field norms at every output
// time, rom/online/modal_truncation.hpp), and Eigen runs them several times faster with
// AVX2 + FMA than with the SSE2 of the x86-64 baseline the rest of aqueous is built for
// (docs/solvers.md, "Dense kernels"). So they exist twice: here for the baseline, and in a
// shared library of their own built for x86-64-v3 (dense_kernels_v3.cpp), chosen at run time
// when the CPU has it. That library keeps its Eigen instantiations to itself (hidden, bound
// locally): one program must not hold Eigen code for two instruction sets under one name,
// and building everything for AVX2 would do that against the Eigen inside libgmsh.
#include <Eigen/Core>

#include <vector>

namespace aqueous::la {

/// C = A B; C must have the size of the product.
void dense_product(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                   Eigen::Ref<Eigen::MatrixXd> C);

/// C = triu(R) B for a square R (its strictly lower part is not read); C must be R.rows() x B.cols().
void upper_triangular_product(const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              Eigen::Ref<Eigen::MatrixXd> C);

/// y = sum_m w_m X(:, columns[m]), y resized to X.rows(): the local sums of an injection query
/// (a bolus' projection on the stored rows of M Phi and of the adjoints near its point).
/// @throws InputError if a column index is outside X or w and columns differ in size
void gathered_combination(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& columns,
                          const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::VectorXd& y);

/// The instruction set the products run in on this machine: "x86-64-v3" (AVX2 + FMA) or "baseline".
const char* dense_kernel_isa();
/// True if this build has the x86-64-v3 library (the compiler could build it).
bool dense_kernels_v3_built();

/// The same products in the baseline build, whatever the CPU (tests compare the two).
void dense_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                            Eigen::Ref<Eigen::MatrixXd> C);
void upper_triangular_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Ref<Eigen::MatrixXd> C);
void gathered_combination_baseline(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& columns,
                                   const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::VectorXd& y);

}  // namespace aqueous::la
