#pragma once
// Shared by the bin's validation programs (dem_quiet_threshold, dem_tap_study): the boxes they
// run, the spread between beds, and comma-separated option lists.  Header only.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/options.h"

namespace rubblequake::dem::study {

/// The boxes of the studies: a preset (ci, laptop), or `quarter-laptop`, the laptop bed's depth on
/// a quarter of its area (2,500 S, 3 M, 1 L in 4.5 m x 4.5 m, 30 m high).  Bed seed `seed`; the
/// reference contacts K, the default step and nothing elided, whatever the preset's defaults.
inline DemParameters box(const std::string& name, unsigned seed) {
  DemParameters p;
  if (name == "quarter-laptop") {
    p = preset("laptop");
    p.bed.classes = {{"S", 0.25, 2500}, {"M", 0.75, 3}, {"L", 1.5, 1}};
    p.bed.box_x = p.bed.box_y = 4.5;
    p.bed.box_height = 30.0;
  } else if (name == "ci" || name == "laptop") {
    p = preset(name);
  } else {
    throw InputError("--preset", "'" + name + "'", "ci | laptop | quarter-laptop");
  }
  // A study's variants are multiples of the reference contacts K at the default step, with no
  // event elided, whatever the preset's own defaults (the laptop preset, the main job's bin,
  // would make `--stiffness 0.1` K/100 and elide the quiet-threshold study's weakest shakings).
  p = reference_shaking(p);
  p.bed.seed = seed;
  p.shake.budget_time = 0.0;
  p.shake.budget_wall = 0.0;
  p.shake.checkpoint_interval = 0.0;
  return p;
}

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
/// The sample standard deviation (n - 1); 0 for fewer than two values.
inline double sdev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

/// Comma-separated finite numbers > 0, in the order given; InputError naming `option` otherwise.
inline std::vector<double> positive_list(const std::string& option, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
      throw InputError(option, "'" + text + "'", "comma-separated numbers > 0");
    v.push_back(x);
  }
  if (v.empty()) throw InputError(option, "empty", "comma-separated numbers > 0");
  return v;
}

}  // namespace rubblequake::dem::study
