#pragma once
// valvesim::postprocess — the statistics of cohort comparisons (issue 8: BAV against TAV):
// per group the mean with its t confidence interval, the median with its distribution-free
// (order-statistic) confidence interval, quartiles; between two groups the Mann-Whitney U
// test with its p-value and effect sizes. Definitions in docs/metrics.md, "Cohort
// statistics". No I/O.
#include <cstddef>
#include <vector>

namespace valvesim::postprocess {

struct Interval {
  double lo, hi;
};

struct GroupSummary {
  std::size_t n = 0;      ///< finite values (NaNs, e.g. a patient whose run failed, are left out)
  double mean, sd;        ///< sd with n - 1 (NaN for n < 2)
  Interval mean_ci;       ///< mean +- t(1 - alpha/2, n - 1) sd / sqrt(n) (NaN for n < 2)
  double median, q1, q3;  ///< quantiles by linear interpolation (R type 7)
  double min, max;
  /// [x(j), x(n+1-j)] with the largest j whose binomial(n, 1/2) tail P(X < j) <= alpha/2;
  /// NaN where no such j exists (n < 6 at 95 %).
  Interval median_ci;
  double median_ci_coverage;  ///< its exact coverage, 1 - 2 P(X < j) (>= the level)
};

/// Summary of `values` at confidence `level` (0.95: 95 % intervals).
/// @throws std::invalid_argument when level is not in (0, 1).
GroupSummary summarise(const std::vector<double>& values, double level = 0.95);

/// Quantile p in [0, 1] of sorted finite values by linear interpolation between order
/// statistics (R type 7, NumPy's default). NaN when empty.
double quantile_sorted(const std::vector<double>& sorted, double p);

struct MannWhitney {
  std::size_t n1 = 0, n2 = 0;
  double u1,
      u2;  ///< U of the first sample (pairs a > b, ties 1/2) and of the second; u1 + u2 = n1 n2
  double p_value;  ///< two-sided
  bool exact;      ///< p from the exact null distribution (no ties, n1 + n2 <= 40)
  double z;        ///< normal approximation with tie and continuity corrections (NaN if exact)
  double rank_biserial;   ///< (u1 - u2) / (n1 n2), in [-1, 1]: > 0 when a tends to be larger
  double superiority;     ///< u1 / (n1 n2): P(a > b) + P(a = b) / 2
  double hodges_lehmann;  ///< median of the pairwise differences a_i - b_j (the shift a - b)
};

/// Mann-Whitney U test of two independent samples (NaNs are left out).
/// @throws std::invalid_argument when a sample has no finite value.
MannWhitney mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace valvesim::postprocess
