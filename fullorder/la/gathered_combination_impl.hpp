#pragma once
// The loop of la::gathered_combination (dense_kernels.hpp), included by the baseline and the
// x86-64-v3 build so both run the same arithmetic: four columns per pass over y, which reads
// y once per four columns instead of once per column (the sum is memory-bound: the columns
// are rows of a stored n x r matrix that a query touches only near its point). Each entry is
// y_i += (w_a X_ia + w_b X_ib) + (w_c X_ic + w_d X_id): the same order in both builds, which
// are compiled without contraction into FMA, so they agree to the bit.
#include <cstddef>
#include <cstdint>

namespace aqueous::la::detail {

inline void gathered_combination_loop(int rows, int n_columns, const double* X, std::int64_t ldx, const int* columns,
                                      const double* w, double* y) {
  int m = 0;
  for (; m + 4 <= n_columns; m += 4) {
    const double* a = X + static_cast<std::int64_t>(columns[m]) * ldx;
    const double* b = X + static_cast<std::int64_t>(columns[m + 1]) * ldx;
    const double* c = X + static_cast<std::int64_t>(columns[m + 2]) * ldx;
    const double* d = X + static_cast<std::int64_t>(columns[m + 3]) * ldx;
    const double wa = w[m], wb = w[m + 1], wc = w[m + 2], wd = w[m + 3];
    for (int i = 0; i < rows; ++i) y[i] += (wa * a[i] + wb * b[i]) + (wc * c[i] + wd * d[i]);
  }
  for (; m < n_columns; ++m) {
    const double* a = X + static_cast<std::int64_t>(columns[m]) * ldx;
    const double wa = w[m];
    for (int i = 0; i < rows; ++i) y[i] += wa * a[i];
  }
}

}  // namespace aqueous::la::detail
