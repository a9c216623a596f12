#include "rubblequake/diffusion/table_damping.h"

#include <cmath>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion {

TransferTable with_damping_rate(const TransferTable& table, double damping_rate) {
  if (!(std::isfinite(damping_rate) && damping_rate >= 0.0))
    throw InputError("damping rate", "got " + format_number(damping_rate) + " 1/s", ">= 0 and finite (2 pi f / Q)");
  TransferTable out = table;
  out.damping_rate = damping_rate;
  const double d = damping_rate - table.damping_rate;
  std::vector<double> factor(table.times.size());
  for (std::size_t k = 0; k < factor.size(); ++k) factor[k] = std::exp(-d * table.times[k]);
  for (std::size_t i = 0; i < out.values.size(); ++i)
    for (std::size_t k = 0; k < factor.size() && k < out.values[i].size(); ++k) {
      out.values[i][k] *= factor[k];
      if (i < out.rates.size() && k < out.rates[i].size()) out.rates[i][k] = out.rates[i][k] * factor[k] - d * out.values[i][k];
    }
  return out;
}

}  // namespace rubblequake::diffusion
