// Cohort statistics against values derived by hand from their definitions and published
// tables (each test names its source).
#include "postprocess/cohort/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "postprocess/report/svg_plot.hpp"

namespace valvesim::postprocess {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The example of SciPy's scipy.stats.mannwhitneyu documentation (ages of males and
// females): U = 17 and the exact two-sided p = 0.1111. By hand: the males' ranks in the
// pooled sample are 3, 5, 7, 8, 9 (sum 32), U1 = 32 - 5*6/2 = 17; U >= 17 means U2 <= 3, which
// 1 + 1 + 2 + 3 = 7 of the C(9, 5) = 126 orderings give (Mann & Whitney 1947's recursion), so
// p = 2 * 7/126. Rank-biserial r = 2*17/20 - 1 = 0.7; P(male > female) = 17/20. The 20
// differences male - female have the median (7 + 7)/2 = 7 (Hodges-Lehmann shift).
TEST(CohortStatistics, MannWhitneyMatchesTheScipyExample) {
  const MannWhitney r = mann_whitney_u({19, 22, 16, 29, 24}, {20, 11, 17, 12});
  EXPECT_DOUBLE_EQ(r.u1, 17.0);
  EXPECT_DOUBLE_EQ(r.u2, 3.0);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p_value, 14.0 / 126.0, 1e-12);
  EXPECT_NEAR(r.rank_biserial, 0.7, 1e-12);
  EXPECT_NEAR(r.superiority, 0.85, 1e-12);
  EXPECT_DOUBLE_EQ(r.hodges_lehmann, 7.0);
  // The test is symmetric: swapping the samples swaps U and the sign of the effect.
  const MannWhitney s = mann_whitney_u({20, 11, 17, 12}, {19, 22, 16, 29, 24});
  EXPECT_DOUBLE_EQ(s.u1, 3.0);
  EXPECT_NEAR(s.p_value, r.p_value, 1e-12);
  EXPECT_NEAR(s.rank_biserial, -0.7, 1e-12);
}

// Complete separation: one ordering of C(n1 + n2, n1) gives U = 0 (Mann & Whitney 1947,
// Table I: P(U <= 0) = 0.050 for 3 and 3, 0.014 for 4 and 4), two-sided twice that.
TEST(CohortStatistics, MannWhitneyExactTailsOfCompleteSeparation) {
  EXPECT_NEAR(mann_whitney_u({1, 2, 3}, {4, 5, 6}).p_value, 2.0 / 20.0, 1e-12);
  EXPECT_NEAR(mann_whitney_u({1, 2, 3, 4}, {5, 6, 7, 8}).p_value, 2.0 / 70.0, 1e-12);
  // identical distributions of ranks: p = 1
  EXPECT_NEAR(mann_whitney_u({1, 4}, {2, 3}).p_value, 1.0, 1e-12);
}

// With a tie the normal approximation is used, with the tie-corrected variance
// n1 n2 / 12 ((n + 1) - sum(t^3 - t) / (n (n - 1))) and the continuity correction (Lehmann
// 1975, Nonparametrics, sec. 1.4). By hand for a = 1 2 3 4, b = 3 5 6 7 8: ranks of a 1, 2,
// 3.5, 5 (sum 11.5), U1 = 1.5; mean 10, variance 20/12 (10 - 6/72) = 16.528, z = -(8.5 - 0.5)
// / 4.0654 = -1.9678, p = erfc(1.9678 / sqrt 2) = 0.049090.
TEST(CohortStatistics, MannWhitneyNormalApproximationWithTies) {
  const MannWhitney r = mann_whitney_u({1, 2, 3, 4}, {3, 5, 6, 7, 8});
  EXPECT_FALSE(r.exact);
  EXPECT_DOUBLE_EQ(r.u1, 1.5);
  EXPECT_NEAR(r.z, -1.9678081, 1e-6);
  EXPECT_NEAR(r.p_value, 0.0490901, 1e-6);
  // NaNs (failed patients) are left out
  const MannWhitney n = mann_whitney_u({1, 2, kNaN, 3, 4}, {3, 5, 6, 7, 8, kNaN});
  EXPECT_EQ(n.n1, 4u);
  EXPECT_EQ(n.n2, 5u);
  EXPECT_DOUBLE_EQ(n.p_value, r.p_value);
  EXPECT_THROW(mann_whitney_u({kNaN}, {1, 2}), std::invalid_argument);
}

// 1..10: mean 5.5, sd 3.0277; t(0.975, 9) = 2.262 (NIST/SEMATECH e-Handbook of Statistical
// Methods, table 1.3.6.7.2), half-width 2.1659. Quartiles by linear interpolation: 3.25,
// 7.75. The median's distribution-free 95 % interval for n = 10 is x(2)..x(9), for n = 20
// x(6)..x(15) (Campbell & Gardner 1988, BMJ 296:1454, table), with exact coverage
// 1 - 2 (1 + 10)/1024 = 0.9785 and 1 - 2 P(Bin(20, 1/2) <= 5) = 0.9586.
TEST(CohortStatistics, GroupSummaryMatchesTablesOfTAndOfOrderStatistics) {
  std::vector<double> x;
  for (int i = 1; i <= 10; ++i) x.push_back(i);
  const GroupSummary s = summarise(x);
  EXPECT_EQ(s.n, 10u);
  EXPECT_DOUBLE_EQ(s.mean, 5.5);
  EXPECT_NEAR(s.sd, 3.0276504, 1e-6);
  EXPECT_NEAR(s.mean_ci.lo, 5.5 - 2.1658506, 1e-6);
  EXPECT_NEAR(s.mean_ci.hi, 5.5 + 2.1658506, 1e-6);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.q1, 3.25);
  EXPECT_DOUBLE_EQ(s.q3, 7.75);
  EXPECT_DOUBLE_EQ(s.median_ci.lo, 2.0);
  EXPECT_DOUBLE_EQ(s.median_ci.hi, 9.0);
  EXPECT_NEAR(s.median_ci_coverage, 0.978515625, 1e-12);

  std::vector<double> y;
  for (int i = 1; i <= 20; ++i) y.push_back(i * 10.0);
  const GroupSummary t = summarise(y);
  EXPECT_DOUBLE_EQ(t.median_ci.lo, 60.0);
  EXPECT_DOUBLE_EQ(t.median_ci.hi, 150.0);
  EXPECT_NEAR(t.median_ci_coverage, 0.9586105, 1e-6);
}

TEST(CohortStatistics, SmallAndEmptyGroupsGiveNaNWhereUndefined) {
  const GroupSummary five = summarise({3, 1, 2, 5, 4});
  EXPECT_DOUBLE_EQ(five.median, 3.0);
  EXPECT_TRUE(std::isnan(five.median_ci.lo));  // P(Bin(5, 1/2) = 0) = 1/32 > 2.5 %
  EXPECT_TRUE(std::isnan(five.median_ci_coverage));
  const GroupSummary one = summarise({kNaN, 7.0});
  EXPECT_EQ(one.n, 1u);
  EXPECT_DOUBLE_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(one.mean_ci.lo));
  const GroupSummary none = summarise({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_THROW(summarise({1, 2}, 1.0), std::invalid_argument);
}

TEST(CohortStatistics, BoxPlotDrawsABoxPerGroupAndADotPerValue) {
  BoxPlotSpec spec;
  spec.title = "Peak jet velocity";
  spec.y_label = "velocity [m/s]";
  spec.groups = {{"TAV (n = 4)", {1.2, 1.4, 1.3, 1.5}, "#1f77b4"},
                 {"BAV (n = 3)", {2.1, kNaN, 2.4, 1.9}, "#d62728"}};
  const std::string svg = svg_box_plot(spec);
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = svg.find(what); at != std::string::npos; at = svg.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(count("<circle"), 7u);                // the NaN is left out
  EXPECT_EQ(count("fill-opacity=\"0.25\""), 2u);  // the boxes
  EXPECT_NE(svg.find("<title>median 1.35</title>"), std::string::npos);
  EXPECT_NE(svg.find("<title>median 2.1</title>"), std::string::npos);
  EXPECT_NE(svg.find("BAV (n = 3)"), std::string::npos);
  spec.groups = {{"empty", {kNaN}, "#000"}};
  EXPECT_THROW(svg_box_plot(spec), std::invalid_argument);
}

}  // namespace
}  // namespace valvesim::postprocess
