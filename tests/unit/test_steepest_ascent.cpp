// The steepest-ascent analysis reproduces the paper's own optimum from its Table 5, and the
// pieces behave as their closed forms say.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/csv_table.hpp"
#include "analysis/steepest_ascent.hpp"
#include "solver/error.hpp"

using namespace plantdem;
using namespace plantdem::analysis;

namespace {

std::vector<ClimbRow> table5() {
  const auto t = read_csv_table(std::string(PLANTDEM_SOURCE_DIR) + "/tests/data/paper_table5.csv");
  std::vector<ClimbRow> rows;
  for (const auto& r : t.rows)
    rows.push_back({r[t.column("step")],
                    {r[t.column("X1")], r[t.column("X2")], r[t.column("X3")], r[t.column("X4")], r[t.column("X5")]},
                    {r[t.column("R_C")], r[t.column("R_L")]}});
  return rows;
}

}  // namespace

TEST(PolyFit, RecoversAnExactCubic) {
  Eigen::VectorXd x(6), y(6);
  for (int i = 0; i < 6; ++i) {
    x[i] = i + 1;
    y[i] = 0.35 + 0.2 * x[i] - 0.02 * x[i] * x[i] + 3.18e-4 * x[i] * x[i] * x[i];
  }
  const auto f = polyfit(x, y, 3);
  EXPECT_NEAR(f.coeffs[3], 3.18e-4, 1e-10);  // exact data: only round-off
  EXPECT_NEAR(f.r_squared, 1.0, 1e-12);
}

TEST(PolyFit, ArgmaxOfAParabolaIsItsVertex) {
  PolyFit f;
  f.coeffs = Eigen::Vector3d(1.0, 2.0, -0.25);  // 1 + 2x - x^2/4, vertex at x = 4
  EXPECT_NEAR(f.argmax(1, 11), 4.0, 1e-12);
  EXPECT_NEAR(f.argmax(5, 11), 5.0, 1e-12);  // decreasing on [5, 11]: the left end
}

TEST(SteepestAscent, PaperTable5GivesThePaperOptimum) {
  const auto rows = table5();
  for (auto degree : {FitDegree::quadratic, FitDegree::cubic}) {
    const auto a = analyse_climb(rows, {"R_C", "R_L"}, degree, "table5");
    // The optimum step lies between 6.3 and 6.45 with either fit (a refit of Table 5: 6.35-6.39).
    EXPECT_GE(a.optimum_step, 6.3);
    EXPECT_LE(a.optimum_step, 6.45);
    // and gives the paper's calibrated set within 1.5 %.
    const double paper[5] = {8.15e9, 1.22e9, 6.65e6, 1.18e5, 4.15e6};
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(a.optimum_params[k], paper[k], 0.015 * paper[k]) << "X" << k + 1;
  }
}

TEST(SteepestAscent, FitsPeakWhereARefitOfTable5Does) {
  const auto a = analyse_climb(table5(), {"R_C", "R_L"}, FitDegree::quadratic, "table5");
  // A refit of Table 5: quadratics peak at 6.47 (R_C) and 6.22 (R_L), cubics at 6.26 and 6.52;
  // 0.01 is the rounding of the quoted values.
  EXPECT_NEAR(a.fits[0].quadratic_optimum, 6.47, 0.01);
  EXPECT_NEAR(a.fits[1].quadratic_optimum, 6.22, 0.01);
  EXPECT_NEAR(a.fits[0].cubic_optimum, 6.26, 0.01);
  EXPECT_NEAR(a.fits[1].cubic_optimum, 6.52, 0.01);
  // The paper's eqs 25-26 report R^2 of 96.65 % and 95.06 % for its cubics; the refit is as good.
  EXPECT_GT(a.fits[0].cubic.r_squared, 0.95);
  EXPECT_GT(a.fits[1].cubic.r_squared, 0.94);
}

TEST(SteepestAscent, Eq22IsTheStraightPath) {
  const auto rows = table5();
  const auto p = params_at_step(rows, 6.375);  // the paper's x = 6.375
  EXPECT_NEAR(p[0], 8.15e9, 1e-6 * 8.15e9);   // 6.0e9 + 5.375 * 0.4e9
  EXPECT_NEAR(p[3], 1.18375e5, 1e-6 * 1.18e5);
}

TEST(SteepestAscent, RowsOffTheStraightClimbAreRefused) {
  auto rows = table5();
  rows[4].params[2] *= 1.5;
  EXPECT_THROW(analyse_climb(rows, {"R_C", "R_L"}, FitDegree::quadratic, "t.csv"), InputError);
  rows = table5();
  rows[3].step = 7;
  EXPECT_THROW(analyse_climb(rows, {"R_C", "R_L"}, FitDegree::quadratic, "t.csv"), InputError);
}
