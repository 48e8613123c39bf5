// Baseline dense kernels and the run-time choice of the x86-64-v3 ones (dense_kernels.hpp).
#include "aqueous/la/dense_kernels.hpp"

#include "aqueous/common/error.hpp"

#if AQUEOUS_HAVE_V3_KERNELS
#include "aqueous/la/dense_kernels_abi.hpp"
#endif

#include <string>

namespace aqueous::la {
namespace {

bool cpu_has_v3() {
#if AQUEOUS_HAVE_V3_KERNELS
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("x86-64-v3") != 0;
  }();
  return has;
#else
  return false;
#endif
}

int index(Eigen::Index n) { return static_cast<int>(n); }

void check(bool ok, const char* what) {
  if (!ok) throw InputError(std::string("dense product: ") + what);
}

}  // namespace

void dense_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                            Eigen::Ref<Eigen::MatrixXd> C) {
  check(A.cols() == B.rows() && C.rows() == A.rows() && C.cols() == B.cols(), "sizes differ");
  C.noalias() = A * B;
}

void upper_triangular_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Ref<Eigen::MatrixXd> C) {
  check(R.rows() == R.cols() && R.cols() == B.rows() && C.rows() == R.rows() && C.cols() == B.cols(), "sizes differ");
  C.noalias() = R.triangularView<Eigen::Upper>() * B;
}

void dense_product(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                   Eigen::Ref<Eigen::MatrixXd> C) {
#if AQUEOUS_HAVE_V3_KERNELS
  if (cpu_has_v3()) {
    check(A.cols() == B.rows() && C.rows() == A.rows() && C.cols() == B.cols(), "sizes differ");
    if (C.size() == 0) return;
    if (A.cols() == 0) {
      C.setZero();
      return;
    }
    aqueous_dense_product_v3(index(A.rows()), index(B.cols()), index(A.cols()), A.data(), index(A.outerStride()),
                             B.data(), index(B.outerStride()), C.data(), index(C.outerStride()));
    return;
  }
#endif
  dense_product_baseline(A, B, C);
}

void upper_triangular_product(const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              Eigen::Ref<Eigen::MatrixXd> C) {
#if AQUEOUS_HAVE_V3_KERNELS
  if (cpu_has_v3()) {
    check(R.rows() == R.cols() && R.cols() == B.rows() && C.rows() == R.rows() && C.cols() == B.cols(), "sizes differ");
    if (C.size() == 0) return;
    aqueous_upper_triangular_product_v3(index(R.rows()), index(B.cols()), R.data(), index(R.outerStride()), B.data(),
                                        index(B.outerStride()), C.data(), index(C.outerStride()));
    return;
  }
#endif
  upper_triangular_product_baseline(R, B, C);
}

const char* dense_kernel_isa() { return cpu_has_v3() ? "x86-64-v3" : "baseline"; }

}  // namespace aqueous::la
