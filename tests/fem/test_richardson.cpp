// Observed order and Richardson extrapolation from three levels (fem/richardson.hpp).
#include "aqueous/common/error.hpp"
#include "aqueous/fem/richardson.hpp"

#include <gtest/gtest.h>

#include <cmath>

using aqueous::fem::richardson_from_counts;

namespace {
/// phi(h) = phi_ext + c h^p with h = N^(-1/3).
double model(double n, double phi_ext, double c, double p) { return phi_ext + c * std::pow(n, -p / 3.0); }
}  // namespace

TEST(Richardson, RecoversOrderAndLimitWithNonUniformRatios) {
  for (double p : {1.0, 2.0, 3.0}) {
    const double n3 = 4.0e4, n2 = 1.1e5, n1 = 3.3e5;  // ratios 2.75 and 3
    const auto r = richardson_from_counts(n3, model(n3, 36.0, -50.0, p), n2, model(n2, 36.0, -50.0, p), n1,
                                          model(n1, 36.0, -50.0, p));
    ASSERT_TRUE(r.monotone);
    EXPECT_TRUE(r.converged_iteration);
    EXPECT_NEAR(r.observed_order, p, 1e-9);
    EXPECT_NEAR(r.extrapolated, 36.0, 1e-9);
    EXPECT_GT(r.gci_fine, 0.0);
  }
}

TEST(Richardson, OscillatoryAndStagnantDataAreNotExtrapolated) {
  const auto osc = richardson_from_counts(1e4, 1.0, 3e4, 1.2, 9e4, 1.1);
  EXPECT_FALSE(osc.monotone);
  EXPECT_NE(osc.note.find("oscillatory"), std::string::npos);
  const auto flat = richardson_from_counts(1e4, 1.0, 3e4, 1.0, 9e4, 1.1);
  EXPECT_FALSE(flat.monotone);
  EXPECT_THROW((void)richardson_from_counts(3e4, 1.0, 1e4, 1.1, 9e4, 1.2), aqueous::InputError);
}

TEST(Richardson, PaperTable2) {
  // The paper's normal/fine/finer (Table 2): 243 619 / 783 189 / 1 942 121 elements,
  // 36.053 / 36.373 / 36.625 um/s. The differences shrink slowly: a low observed order.
  const auto r = richardson_from_counts(243619, 36.053, 783189, 36.373, 1942121, 36.625);
  ASSERT_TRUE(r.monotone);
  std::printf("[ info ] paper Table 2: p = %.3f, extrapolated %.3f um/s, GCI %.2f %%\n", r.observed_order,
              r.extrapolated, 100 * r.gci_fine);
  EXPECT_LT(r.observed_order, 0.5);  // far from the asymptotic range
  EXPECT_GT(r.extrapolated, 36.625);
}
