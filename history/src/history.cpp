#include "rubblequake/history/history.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::history {

LimitsChoice parse_limits_choice(const std::string& n) {
  if (n == "given") return LimitsChoice::Given;
  if (n == "computed") return LimitsChoice::Computed;
  throw InputError("limits", "unknown value '" + n + "'", "given | computed");
}
std::string to_string(LimitsChoice c) { return c == LimitsChoice::Given ? "given" : "computed"; }

void HistoryConfig::validate() const {
  body.validate();
  seismic.validate();
  physical::require("impactor density", impactor_density, physical::density);
  physical::require("source width", source_width, physical::source_width);
  physical::require("surface density", surface_density, physical::density);
  require_positive("paper d-min", paper_d_min, "m");
  require_non_negative("normalisation factor", normalisation_factor, "(0 = from the normalisation choice)");
  population.validate();
  physical::require("lifetime", lifetime / constants::seconds_per_year, physical::lifetime_years);
  physical::require("collision radius", collision_radius, physical::body_length);
  if (limits == LimitsChoice::Given) bins.validate();
  require_in_range("Q* fraction", qstar.fraction, 1e-300, 1.0, "");
  if (histories < 1) throw InputError("histories", "got " + std::to_string(histories), ">= 1");
  if (threads < 1) throw InputError("threads", "got " + std::to_string(threads), ">= 1");
  if (gamma3_histories < 0)
    throw InputError("Gamma_3 histories", "got " + std::to_string(gamma3_histories), ">= 0 (0 = Histories)");
  if (gamma_bins_per_decade < 1)
    throw InputError("gamma bins per decade", "got " + std::to_string(gamma_bins_per_decade), ">= 1");
  load.validate();
  gravity.validate();
}

std::map<std::string, std::string> HistoryConfig::attributes() const {
  std::map<std::string, std::string> a;
  auto n = [](double v) { return format_number(v); };
  a["body_axes_m"] = n(body.axes[0]) + "," + n(body.axes[1]) + "," + n(body.axes[2]);
  a["bulk_density_kg_per_m3"] = n(body.bulk_density);
  a["impact_velocity_m_per_s"] = n(seismic.impact_velocity);
  a["quality"] = n(seismic.quality);
  a["diffusivity_m2_per_s"] = n(seismic.diffusivity);
  a["seismic_efficiency"] = n(seismic.efficiency);
  a["seismic_frequency_hz"] = n(seismic.frequency);
  a["impactor_density_kg_per_m3"] = n(impactor_density);
  a["source_width_m"] = n(source_width);
  a["surface_density_kg_per_m3"] = n(surface_density);
  a["normalisation"] = diffusion::to_string(normalisation);
  a["normalisation_factor_given"] = n(normalisation_factor);
  a["population_c_d"] = n(population.c_d);
  a["population_slope"] = n(population.slope);
  a["intrinsic_probability_per_km2_yr"] = n(population.intrinsic_probability);
  a["collision_radius_m"] = n(collision_radius);
  a["lifetime_s"] = n(lifetime);
  a["limits"] = to_string(limits);
  a["d_min_m"] = n(bins.d_min);
  a["d_cut_m"] = n(bins.d_cut);
  a["d_max_m"] = n(bins.d_max);
  a["qstar_velocity_law"] = to_string(qstar.law);
  a["qstar_fraction"] = n(qstar.fraction);
  a["size_distribution"] = to_string(sizes.distribution);
  a["exponential_rate_per_m"] = n(sizes.exponential_rate);
  a["site_distribution"] = to_string(sites.distribution);
  a["grid_latitudes"] = std::to_string(sites.grid_latitudes);
  a["counts"] = fixed_counts ? "fixed" : "poisson";
  a["histories"] = std::to_string(histories);
  a["gamma3_histories"] = std::to_string(gamma3_history_count());
  a["seed"] = std::to_string(seed);
  a["loading"] = loading;
  a["patch"] = patch;
  a["duration_model"] = to_string(load.duration);
  a["fall_off_fraction"] = n(load.fall_off_fraction);
  a["gamma_min_lift_off"] = n(load.gamma_min);
  a["fixed_duration_s"] = n(load.fixed_duration);
  a["gravity"] = gravity.choice;
  a["gravity_value_m_per_s2"] = n(gravity.value);
  a["schedule"] = to_string(schedule);
  a["gamma_eq_choice"] = to_string(gamma_eq);
  a["energy_reading"] = to_string(reading);
  a["gamma_bins_per_decade"] = std::to_string(gamma_bins_per_decade);
  return a;
}

// The loading model's inputs of a history configuration (the patch is set by the caller).
static diffusion::LoadingSpec loading_spec(const HistoryConfig& c) {
  diffusion::LoadingSpec spec;
  spec.body = c.body;
  spec.diffusion.diffusivity = c.seismic.diffusivity;
  spec.diffusion.frequency = c.seismic.frequency;
  spec.diffusion.quality = c.seismic.quality;
  spec.diffusion.source_width = c.source_width;
  return spec;
}

std::unique_ptr<diffusion::PatchSignal> make_loading(const HistoryConfig& c) {
  const Ellipsoid e = Ellipsoid::from_full_axes(c.body.axes);
  diffusion::LoadingSpec spec = loading_spec(c);
  spec.patch = parse_surface_point("patch", c.patch, e);
  return diffusion::make_patch_signal(c.loading, spec);
}

ImpactPointRatios impact_point_ratios(const HistoryConfig& c, const std::vector<Impact>& impacts,
                                      const std::vector<ImpactLoad>& loads, double until, std::size_t max_impacts) {
  if (impacts.size() != loads.size()) throw RunError("impact_point_ratios: impacts and loads differ in size");
  const auto loading = make_loading(c);
  const Vec3 x = loading->patch();
  const bool tied = c.loading.rfind("table:", 0) == 0;
  ImpactPointRatios out;
  out.reference = tied ? "self-at-X" : "impact-point";
  auto self_peak = [](const diffusion::PatchSignal& s, const Vec3& p) {
    try {
      const double e = s.metrics(p).peak_value;
      return std::isfinite(e) && e > 0 ? e : std::numeric_limits<double>::infinity();
    } catch (const InputError&) {  // sigma = 0: the self-signal is infinite
      return std::numeric_limits<double>::infinity();
    }
  };
  const double eps_self_x = tied ? self_peak(*loading, x) : 0.0;
  diffusion::LoadingSpec spec = loading_spec(c);
  for (std::size_t i = 0; i < impacts.size() && out.rows.size() < max_impacts; ++i) {
    if (!(impacts[i].time < until)) continue;
    ImpactPointRatio r;
    r.index = i;
    r.time = impacts[i].time;
    r.distance = distance(impacts[i].site, x);
    r.diameter = impacts[i].diameter;
    r.bin = impacts[i].bin;
    r.eps_x = loads[i].peak_eps;
    if (tied) {
      r.eps_0 = eps_self_x;
    } else {
      spec.patch = impacts[i].site;
      r.eps_0 = self_peak(*diffusion::make_patch_signal(c.loading, spec), impacts[i].site);
    }
    r.ratio = std::isfinite(r.eps_0) ? r.eps_x / r.eps_0 : 0.0;
    out.rows.push_back(r);
  }
  return out;
}

ShakingSetup shaking_setup(const HistoryConfig& c, const diffusion::PatchSignal& loading) {
  ShakingSetup s;
  s.surface_density = c.surface_density;
  s.frequency = c.seismic.frequency;
  s.efficiency = c.seismic.efficiency;
  s.impactor_density = c.impactor_density;
  s.impact_velocity = c.seismic.impact_velocity;
  if (c.normalisation_factor > 0.0) {
    s.normalisation_factor = c.normalisation_factor;
  } else if (c.normalisation == diffusion::EnergyNormalisation::PaperImplied) {
    // The paper's statement (D_min = 0.015 m) is made with its one constant g (Body/Surface
    // gravity, 8.5e-5 m/s^2), so N is fixed with that g whatever the gravity choice; under
    // "local" Gamma then differs from the paper's by g_paper / g(X).
    GravityModel paper_g;
    paper_g.value = c.gravity.value;
    s.normalisation_factor =
        paper_implied_normalisation(loading, Ellipsoid::from_full_axes(c.body.axes), s, paper_g, c.paper_d_min);
  }
  return s;
}

// The loading options of c: the `all` schedule plays the bin-1 impacts one by one, so they get
// envelopes as the bin-2 ones do.
static LoadingOptions loading_options_of(const HistoryConfig& c) {
  LoadingOptions o = c.load;
  o.envelopes_of_bin1 = c.schedule == ScheduleKind::ALL;
  return o;
}


LoadedHistory sample_and_load(const HistoryConfig& c, const HistorySpec& spec, const diffusion::PatchSignal& loading,
                              const ShakingSetup& shaking, std::uint64_t seed) {
  LoadedHistory h;
  h.impacts = sample_history(spec, seed);
  h.loads = load_history(h.impacts, loading, spec.body, shaking, c.gravity, loading_options_of(c));
  h.totals = history_totals(h.impacts, h.loads, c.gamma_bins_per_decade);
  return h;
}

namespace {
// The sampler's description of the histories of c, with the bins and expected counts of r.
HistorySpec history_spec(const HistoryConfig& c, const HistoryResult& r) {
  HistorySpec spec;
  spec.body = Ellipsoid::from_full_axes(c.body.axes);
  spec.bins = r.bins;
  spec.expected = r.populations.expected;
  spec.fixed_counts = c.fixed_counts;
  spec.lifetime = c.lifetime;
  spec.sizes = c.sizes;
  spec.sizes.slope = c.population.slope;
  spec.sites = c.sites;
  return spec;
}
// The schedule of one history's impacts and loads, with the ensemble's Gamma_eq (r.gamma_eq).
ShakingSchedule schedule_of(const HistoryConfig& c, const HistoryResult& r, const std::vector<Impact>& impacts,
                            const std::vector<ImpactLoad>& loads, std::uint64_t seed) {
  ScheduleOptions so;
  so.kind = c.schedule;
  so.gamma_eq = r.gamma_eq;
  so.reading = c.reading;
  so.frequency = c.seismic.frequency;
  so.gravity = c.gravity.at(r.patch);
  ShakingSchedule s = build_schedule(impacts, loads, so);
  for (const auto& [k, v] : c.attributes()) s.attributes[k] = v;
  s.attributes["normalisation_factor"] = format_number(r.normalisation_factor);
  s.attributes["loading_model"] = r.loading_model;
  s.attributes["gravity_at_patch_m_per_s2"] = format_number(so.gravity);
  s.attributes["gamma1"] = format_number(r.gamma1);
  s.attributes["gamma2"] = format_number(r.gamma2);
  s.attributes["gamma3"] = format_number(r.gamma3);
  s.attributes["gamma3_bin2"] = format_number(r.gamma3_bin2);
  s.attributes["history_seed"] = std::to_string(seed);
  return s;
}
}  // namespace

HistoryResult run_history(const HistoryConfig& c, const ProgressFn& progress) {
  c.validate();
  HistoryResult r;
  const Ellipsoid body = Ellipsoid::from_full_axes(c.body.axes);
  const auto loading = make_loading(c);
  r.patch = loading->patch();
  r.loading_model = loading->model_name();
  const ShakingSetup shaking = shaking_setup(c, *loading);
  r.normalisation_factor = shaking.normalisation_factor;
  r.limits = impactor_limits(*loading, body, c.body.bulk_density, c.collision_radius, shaking, c.gravity, c.qstar,
                             c.gamma_min_limit, c.gamma_cut_limit);

  r.bins = c.bins;
  if (c.limits == LimitsChoice::Computed) {
    r.bins.d_min = r.limits.d_min;
    r.bins.d_max = r.limits.d_max;
    if (std::isfinite(r.limits.d_cut)) r.bins.d_cut = r.limits.d_cut;
  }
  // Populations; with computed limits the size range may be empty or D_c outside it.
  {
    BinEdges b = r.bins;
    const double lo = b.d_min, hi = b.d_max;
    if (!(lo < hi)) {
      r.no_impacts = true;
      r.populations = Populations{};
    } else {
      const double cut = std::min(hi, std::max(lo, b.d_cut));
      for (int bin = 1; bin <= 2; ++bin) {
        const double a = bin == 1 ? lo : cut, z = bin == 1 ? cut : hi;
        r.populations.objects[bin - 1] = a < z ? c.population.objects_between(a, z) : 0.0;
        r.populations.expected[bin - 1] =
            a < z ? c.population.expected_impacts(a, z, c.collision_radius, c.lifetime) : 0.0;
      }
      // D_c outside the computed size range: one bin is empty (its expected count is 0); its
      // edges are moved next to the range's end so that the sampler sees ordered bins.
      r.bins.d_cut = cut;
      if (!(cut > lo)) r.bins.d_cut = lo * (1.0 + 1e-12);
      if (!(cut < hi)) r.bins.d_cut = hi * (1.0 - 1e-12);
    }
  }
  if (r.no_impacts) return r;

  const HistorySpec spec = history_spec(c, r);

  // History 0 is timed in its two steps; all histories go through the same thread pool.
  // Histories beyond c.histories, up to the Gamma_3 count, are sampled for their totals alone.
  const int n_total = std::max(c.histories, c.gamma3_history_count());
  r.ensemble.resize(n_total);
  {
    const auto t0 = std::chrono::steady_clock::now();
    r.impacts = sample_history(spec, ensemble_seed(c.seed, 0));
    const auto t1 = std::chrono::steady_clock::now();
    r.loads = load_history(r.impacts, *loading, body, shaking, c.gravity, loading_options_of(c));
    const auto t2 = std::chrono::steady_clock::now();
    r.sampling_seconds = std::chrono::duration<double>(t1 - t0).count();
    r.loading_seconds = std::chrono::duration<double>(t2 - t1).count();
    r.ensemble[0] = {ensemble_seed(c.seed, 0), history_totals(r.impacts, r.loads, c.gamma_bins_per_decade)};
  }
  HistoryConfig members = c;  // histories k > 0 give totals only: no envelopes
  members.load.envelope_points = 0;
  std::atomic<long> next{1}, done{1};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      const long k = next++;
      if (k >= n_total) return;
      try {
        const std::uint64_t s = ensemble_seed(c.seed, static_cast<std::uint64_t>(k));
        r.ensemble[k] = {s, sample_and_load(members, spec, *loading, shaking, s).totals};
      } catch (...) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
      const long d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, n_total);
      }
    }
  };
  if (progress) progress(1, n_total);
  if (n_total > 1) {
    std::vector<std::thread> pool;
    for (int t = 0; t < std::min(c.threads, n_total - 1); ++t) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
  }

  const HistoryTotals& t0 = r.ensemble[0].totals;
  r.gamma1 = t0.gamma_mean;
  r.gamma2 = t0.gamma_mid;
  double sum_mode = 0.0, sum_mode_bin2 = 0.0;
  const int n3 = c.gamma3_history_count();
  for (int k = 0; k < n3; ++k)
    sum_mode += r.ensemble[k].totals.gamma_mode, sum_mode_bin2 += r.ensemble[k].totals.gamma_mode_bin2;
  r.gamma3 = sum_mode / n3;
  r.gamma3_bin2 = sum_mode_bin2 / n3;
  r.ensemble.resize(c.histories);  // the members; the extra histories gave their totals to Gamma_3
  switch (c.gamma_eq) {
    case GammaEq::Gamma1: r.gamma_eq = r.gamma1; break;
    case GammaEq::Gamma2: r.gamma_eq = r.gamma2; break;
    case GammaEq::Gamma3: r.gamma_eq = r.gamma3; break;
    case GammaEq::Gamma3Bin2: r.gamma_eq = r.gamma3_bin2; break;
  }

  r.schedule = schedule_of(c, r, r.impacts, r.loads, r.ensemble[0].seed);
  return r;
}

ShakingSchedule member_schedule(const HistoryConfig& c, const HistoryResult& r, int k) {
  if (r.no_impacts || k < 0 || k >= static_cast<int>(r.ensemble.size()))
    throw RunError("member_schedule: history " + std::to_string(k) + " is not in the ensemble of " +
                   std::to_string(r.ensemble.size()));
  if (k == 0) return r.schedule;
  const auto loading = make_loading(c);
  const ShakingSetup shaking = shaking_setup(c, *loading);
  // With the full loading options of c (the envelopes of bin 2 included, as history 0 has them).
  const LoadedHistory h = sample_and_load(c, history_spec(c, r), *loading, shaking, r.ensemble[k].seed);
  return schedule_of(c, r, h.impacts, h.loads, r.ensemble[k].seed);
}

std::vector<SizeSweepRow> limits_against_size(const HistoryConfig& c, const std::vector<double>& diameters,
                                              bool scale_gravity, bool scale_frequency) {
  const auto ref_loading = make_loading(c);
  const ShakingSetup ref_shaking = shaking_setup(c, *ref_loading);  // N stays that of the reference body
  const double d_ref = 2.0 * c.collision_radius;
  const Vec3 ref_patch = ref_loading->patch();
  std::vector<SizeSweepRow> rows;
  for (double d : diameters) {
    require_positive("body diameter", d, "m");
    const double k = d / d_ref;
    HistoryConfig s = c;
    s.body.axes = {c.body.axes[0] * k, c.body.axes[1] * k, c.body.axes[2] * k};
    s.collision_radius = c.collision_radius * k;
    s.patch = format_number(ref_patch[0] * k) + "," + format_number(ref_patch[1] * k) + "," + format_number(ref_patch[2] * k);
    {  // exact scaled patch (format_number rounds): give it through the body frame directly
      char buf[200];
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", ref_patch[0] * k, ref_patch[1] * k, ref_patch[2] * k);
      s.patch = buf;
    }
    if (scale_gravity && s.gravity.choice == "constant") s.gravity.value = c.gravity.value * k;
    // local: the homogeneous ellipsoid scaled by k at the same density and spin period has
    // g(k x) = k g(x) exactly (attraction G rho times a length, centrifugal omega^2 times a
    // length), so the reference body's function serves the scaled one.
    if (scale_gravity && s.gravity.choice == "local" && c.gravity.local)
      s.gravity.local = [f = c.gravity.local, k](const Vec3& p) { return k * f(Vec3{p[0] / k, p[1] / k, p[2] / k}); };
    if (!scale_gravity && s.gravity.choice == "local" && c.gravity.local)
      s.gravity.local = [f = c.gravity.local, k](const Vec3& p) { return f(Vec3{p[0] / k, p[1] / k, p[2] / k}); };
    if (scale_frequency) s.seismic.frequency = c.seismic.frequency / k;
    s.normalisation_factor = ref_shaking.normalisation_factor;
    const auto loading = make_loading(s);
    const ShakingSetup sh = shaking_setup(s, *loading);
    const LimitsResult l = impactor_limits(*loading, Ellipsoid::from_full_axes(s.body.axes), s.body.bulk_density,
                                           s.collision_radius, sh, s.gravity, s.qstar, s.gamma_min_limit, s.gamma_cut_limit);
    rows.push_back({d, l.d_min, l.d_cut, l.d_max, l.gravity, s.seismic.frequency});
  }
  return rows;
}

}  // namespace rubblequake::history
