#pragma once
// Comparing two loadings of the same history impact by impact (the cuboid against a transfer
// table, one mesh size against another, one frequency against another): the distribution of
// the ratios a_i / b_i of a per-impact quantity (Gamma_i, the duration, ...).
#include <cstddef>
#include <vector>

namespace rubblequake::history {

struct RatioSummary {
  std::size_t count = 0;      ///< pairs used: a_i, b_i finite and b_i > 0
  std::size_t skipped = 0;    ///< pairs left out (b_i <= 0 or a value not finite)
  double median = 0.0, p05 = 0.0, p95 = 0.0, min = 0.0, max = 0.0;  ///< of a_i / b_i
  double max_abs_change = 0.0;  ///< max_i |a_i / b_i - 1|
  double p99_abs_change = 0.0;  ///< 99th percentile of |a_i / b_i - 1|
};

/// Quantile q in [0, 1] of `sorted` (ascending, not empty) by linear interpolation between order
/// statistics (position q (n - 1), "type 7").
double quantile(const std::vector<double>& sorted, double q);

/// The ratios a_i / b_i (a and b of the same length, else InputError("ratio", ...)); all fields
/// 0 if no pair is usable.
RatioSummary ratio_summary(const std::vector<double>& a, const std::vector<double>& b);

/// (a - b) / b; 0 if a == b (also both 0), +-inf if only b is 0.
double relative_change(double a, double b);

}  // namespace rubblequake::history
