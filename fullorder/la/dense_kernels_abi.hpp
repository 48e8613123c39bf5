#pragma once
#include <cstdint>

// The C interface of the x86-64-v3 dense kernels (dense_kernels.hpp): plain column-major
// arrays with leading dimensions, so no Eigen type crosses between the two builds.
extern "C" {
/// C (m x n, ldc) = A (m x k, lda) B (k x n, ldb)
void aqueous_dense_product_v3(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C,
                              int ldc);
/// C (k x n, ldc) = triu(R) (k x k, ldr) B (k x n, ldb)
void aqueous_upper_triangular_product_v3(int k, int n, const double* R, int ldr, const double* B, int ldb, double* C,
                                         int ldc);
/// y (rows) += sum_m w[m] X(:, columns[m]), X column-major with leading dimension ldx
void aqueous_gathered_combination_v3(int rows, int n_columns, const double* X, std::int64_t ldx, const int* columns,
                                     const double* w, double* y);
}
