#include "postprocess/cohort/statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace valvesim::postprocess {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> finite_sorted(const std::vector<double>& values) {
  std::vector<double> out;
  for (double v : values)
    if (std::isfinite(v)) out.push_back(v);
  std::sort(out.begin(), out.end());
  return out;
}

// Midranks (1-based) of the pooled sorted sample and the tie term sum(t^3 - t).
struct Ranks {
  std::vector<double> rank_of_a, rank_of_b;
  double tie_term = 0;
  bool ties = false;
};

Ranks midranks(const std::vector<double>& a, const std::vector<double>& b) {
  struct Item {
    double value;
    int sample;
    std::size_t index;
  };
  std::vector<Item> all;
  for (std::size_t i = 0; i < a.size(); ++i) all.push_back({a[i], 0, i});
  for (std::size_t i = 0; i < b.size(); ++i) all.push_back({b[i], 1, i});
  std::sort(all.begin(), all.end(), [](const Item& x, const Item& y) { return x.value < y.value; });
  Ranks r;
  r.rank_of_a.resize(a.size());
  r.rank_of_b.resize(b.size());
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j + 1 < all.size() && all[j + 1].value == all[i].value) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    const double t = static_cast<double>(j - i + 1);
    if (t > 1) {
      r.ties = true;
      r.tie_term += t * t * t - t;
    }
    for (std::size_t k = i; k <= j; ++k) {
      (all[k].sample == 0 ? r.rank_of_a : r.rank_of_b)[all[k].index] = mid;
    }
    i = j + 1;
  }
  return r;
}

// Number of orderings of m a's and n b's with U_a = u, for u = 0 .. m n (Mann & Whitney
// 1947: f(m, n; u) = f(m - 1, n; u - n) + f(m, n - 1; u)).
std::vector<double> exact_u_counts(std::size_t m, std::size_t n) {
  // table[i][j] = counts for i a's and j b's
  std::vector<std::vector<std::vector<double>>> table(m + 1,
                                                      std::vector<std::vector<double>>(n + 1));
  for (std::size_t i = 0; i <= m; ++i) {
    for (std::size_t j = 0; j <= n; ++j) {
      std::vector<double>& f = table[i][j];
      f.assign(i * j + 1, 0.0);
      if (i == 0 || j == 0) {
        f[0] = 1;
        continue;
      }
      // the largest value is an a (it beats all j b's) or a b
      const std::vector<double>& with_a = table[i - 1][j];
      for (std::size_t u = 0; u < with_a.size(); ++u) f[u + j] += with_a[u];
      const std::vector<double>& with_b = table[i][j - 1];
      for (std::size_t u = 0; u < with_b.size(); ++u) f[u] += with_b[u];
    }
  }
  return table[m][n];
}

}  // namespace

double quantile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

GroupSummary summarise(const std::vector<double>& values, double level) {
  if (!(level > 0 && level < 1)) throw std::invalid_argument("summarise: level must be in (0, 1)");
  const std::vector<double> x = finite_sorted(values);
  GroupSummary s;
  s.n = x.size();
  const double alpha = 1 - level;
  s.mean = s.sd = s.median = s.q1 = s.q3 = s.min = s.max = kNaN;
  s.mean_ci = s.median_ci = {kNaN, kNaN};
  s.median_ci_coverage = kNaN;
  if (x.empty()) return s;
  const double n = static_cast<double>(x.size());
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / n;
  s.min = x.front();
  s.max = x.back();
  s.median = quantile_sorted(x, 0.5);
  s.q1 = quantile_sorted(x, 0.25);
  s.q3 = quantile_sorted(x, 0.75);
  if (x.size() >= 2) {
    double ss = 0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / (n - 1));
    const boost::math::students_t t(n - 1);
    const double half =
        boost::math::quantile(boost::math::complement(t, alpha / 2)) * s.sd / std::sqrt(n);
    s.mean_ci = {s.mean - half, s.mean + half};
  }
  // Order-statistic interval of the median: P(X < j) = P(X <= j - 1) for X ~ Bin(n, 1/2).
  const boost::math::binomial_distribution<double> bin(n, 0.5);
  std::size_t j = 0;
  double tail = 0;
  for (std::size_t k = 1; 2 * k <= x.size(); ++k) {
    const double p = boost::math::cdf(bin, static_cast<double>(k - 1));
    if (p > alpha / 2) break;
    j = k;
    tail = p;
  }
  if (j > 0) {
    s.median_ci = {x[j - 1], x[x.size() - j]};
    s.median_ci_coverage = 1 - 2 * tail;
  }
  return s;
}

MannWhitney mann_whitney_u(const std::vector<double>& a_in, const std::vector<double>& b_in) {
  std::vector<double> a, b;
  for (double v : a_in)
    if (std::isfinite(v)) a.push_back(v);
  for (double v : b_in)
    if (std::isfinite(v)) b.push_back(v);
  if (a.empty() || b.empty()) {
    throw std::invalid_argument("mann_whitney_u: each sample needs a finite value");
  }
  MannWhitney r;
  r.n1 = a.size();
  r.n2 = b.size();
  const double n1 = static_cast<double>(r.n1), n2 = static_cast<double>(r.n2);
  const Ranks ranks = midranks(a, b);
  double rank_sum = 0;
  for (double v : ranks.rank_of_a) rank_sum += v;
  r.u1 = rank_sum - n1 * (n1 + 1) / 2;
  r.u2 = n1 * n2 - r.u1;
  r.rank_biserial = (r.u1 - r.u2) / (n1 * n2);
  r.superiority = r.u1 / (n1 * n2);
  std::vector<double> diffs;
  diffs.reserve(r.n1 * r.n2);
  for (double x : a)
    for (double y : b) diffs.push_back(x - y);
  std::sort(diffs.begin(), diffs.end());
  r.hodges_lehmann = quantile_sorted(diffs, 0.5);

  r.exact = !ranks.ties && r.n1 + r.n2 <= 40;
  r.z = kNaN;
  if (r.exact) {
    const std::vector<double> counts = exact_u_counts(r.n1, r.n2);
    double total = 0;
    for (double c : counts) total += c;
    const auto u = static_cast<std::size_t>(std::lround(r.u1));
    double below = 0, above = 0;  // P(U <= u), P(U >= u)
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (k <= u) below += counts[k];
      if (k >= u) above += counts[k];
    }
    r.p_value = std::min(1.0, 2 * std::min(below, above) / total);
  } else {
    const double n = n1 + n2;
    const double mu = n1 * n2 / 2;
    const double var = n1 * n2 / 12 * ((n + 1) - ranks.tie_term / (n * (n - 1)));
    const double dev = std::max(0.0, std::abs(r.u1 - mu) - 0.5);  // continuity correction
    r.z = var > 0 ? std::copysign(dev / std::sqrt(var), r.u1 - mu) : 0.0;
    r.p_value = var > 0 ? std::min(1.0, std::erfc(std::abs(r.z) / std::sqrt(2.0))) : 1.0;
  }
  return r;
}

}  // namespace valvesim::postprocess
