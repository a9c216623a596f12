#include "rubblequake/history/comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rubblequake/core/errors.h"

namespace rubblequake::history {

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw InputError("quantile", "of no values", "at least one value");
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

RatioSummary ratio_summary(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw InputError("ratio", std::to_string(a.size()) + " values against " + std::to_string(b.size()),
                     "two per-impact lists of the same history (same length)");
  RatioSummary s;
  std::vector<double> r, dev;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i]) && b[i] > 0.0) {
      r.push_back(a[i] / b[i]);
      dev.push_back(std::fabs(a[i] / b[i] - 1.0));
    } else {
      ++s.skipped;
    }
  }
  s.count = r.size();
  if (r.empty()) return s;
  std::sort(r.begin(), r.end());
  std::sort(dev.begin(), dev.end());
  s.median = quantile(r, 0.5);
  s.p05 = quantile(r, 0.05);
  s.p95 = quantile(r, 0.95);
  s.min = r.front();
  s.max = r.back();
  s.max_abs_change = dev.back();
  s.p99_abs_change = quantile(dev, 0.99);
  return s;
}

double relative_change(double a, double b) {
  if (a == b) return 0.0;
  if (b == 0.0) return a > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
  return (a - b) / b;
}

}  // namespace rubblequake::history
