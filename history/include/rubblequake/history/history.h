#pragma once
// The collision-history stage in one call: limits, populations, an ensemble of seeded
// histories, the loads at the patch X, Gamma_eq and the shaking schedule (docs/history.md).
// A research code fills HistoryConfig (defaults = the paper's Itokawa case) and calls
// run_history(); the command line (`rubblequake history`) and .prm files do the same.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/core/schedule.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/diffusion/shaking.h"
#include "rubblequake/history/limits.h"
#include "rubblequake/history/loading.h"
#include "rubblequake/history/population.h"
#include "rubblequake/history/sampling.h"
#include "rubblequake/history/schedules.h"

namespace rubblequake::history {

enum class LimitsChoice { Given, Computed };
LimitsChoice parse_limits_choice(const std::string& name);  ///< "given" | "computed"
std::string to_string(LimitsChoice c);

struct HistoryConfig {
  // The body, its seismic properties, the impactor, the source and the normalisation.
  Body body;                      ///< full axes, bulk density (spin and g are not used here)
  SeismicProperties seismic;      ///< v_i, Q, K, eta, f
  double impactor_density = Impactor{}.density;  ///< kg/m^3
  double source_width = 0.0;      ///< sigma, m (needed > 0 for a computed D_c)
  double surface_density = diffusion::ShakingModel{}.surface_density;  ///< rho_a, kg/m^3
  diffusion::EnergyNormalisation normalisation = diffusion::EnergyNormalisation::Conserving;
  double paper_d_min = 0.015;     ///< the D_min that defines the paper-implied N, m
  double normalisation_factor = 0.0;  ///< > 0: this N overrides the normalisation choice

  // Populations and limits.
  PopulationModel population;
  double collision_radius = 156.5;  ///< R of eq. 3.15, m (tab:noofimpacts: 0.313 km / 2)
  double lifetime = 1e7 * 365.25 * 86400.0;  ///< s (10 Myr)
  LimitsChoice limits = LimitsChoice::Given;
  BinEdges bins;                  ///< used as given, or replaced by the computed limits
  QStarModel qstar;
  double gamma_min_limit = 1.0;   ///< Gamma of D_min at the farthest point
  double gamma_cut_limit = 100.0; ///< Gamma of D_c at the impact point

  // Sampling.
  SizeModel sizes;
  SiteModel sites;
  bool fixed_counts = false;
  int histories = 1;
  std::uint64_t seed = 1;
  int threads = 1;

  // Loading at the patch.
  std::string loading = "cuboid";  ///< make_patch_signal name: cuboid | cuboid:equal-volume | table:FILE
  std::string patch = "X2";        ///< X1 | X2 | X3 | x,y,z (body frame)
  LoadingOptions load;
  GravityModel gravity;

  // Schedule.
  /// The default is the complete schedule, every impact its own event (the paper's "ideal
  /// simulation"), the main job's (docs/dem.md section 4); the paper's own runs are SEE and EE.
  ScheduleKind schedule = ScheduleKind::ALL;
  GammaEq gamma_eq = GammaEq::Gamma3;
  EnergyReading reading = EnergyReading::Dissipated;
  int gamma_bins_per_decade = 10;  ///< histogram resolution of the modal Gamma (Gamma_3)
  /// Histories Gamma_3 (both readings) averages over; 0: the ensemble's `histories`.  More than
  /// `histories` samples and loads the extra ones for their totals only (the paper's Gamma_3 is a
  /// mean over 10 histories, while a run shakes a bin for each of its `histories`).
  int gamma3_histories = 0;
  int gamma3_history_count() const { return gamma3_histories > 0 ? gamma3_histories : histories; }

  void validate() const;  ///< InputError naming the first bad parameter
  /// Every input as "key = value" strings (schedule and HDF5 attributes).
  std::map<std::string, std::string> attributes() const;
};

struct EnsembleMember {
  std::uint64_t seed = 0;
  HistoryTotals totals;
};

struct HistoryResult {
  LimitsResult limits;          ///< computed limits (d_cut NaN if sigma = 0)
  BinEdges bins;                ///< the bins used
  Populations populations;      ///< objects and expected impacts per bin
  double normalisation_factor = 1.0;
  Vec3 patch{};
  std::string loading_model;
  std::vector<Impact> impacts;  ///< history 0 of the ensemble
  std::vector<ImpactLoad> loads;
  std::vector<EnsembleMember> ensemble;  ///< every history (index 0 = the one above)
  double gamma1 = 0.0, gamma2 = 0.0, gamma3 = 0.0;  ///< of history 0; gamma3 = ensemble mean of modes
  double gamma3_bin2 = 0.0;  ///< ensemble mean of the bin-2 modes (Gamma eq = gamma3-bin2)
  double gamma_eq = 0.0;
  ShakingSchedule schedule;     ///< of history 0 (empty if no_impacts)
  bool no_impacts = false;      ///< computed limits leave no size range (D_min >= D_max)
  double sampling_seconds = 0.0, loading_seconds = 0.0;  ///< wall time of history 0's two steps
};

/// fig:ehistory: the peak eps_p an impact delivers at X relative to the peak eps_p0 at the
/// impact point itself (the same loading model with its patch at the impact site: the
/// self-signal, finite only for a source width sigma > 0).  A table model is tied to its patch:
/// there eps_p0 is the self-signal at X (the same for every impact; reference "self-at-X").
struct ImpactPointRatio {
  std::size_t index = 0;     ///< into the history's impacts
  double time = 0.0;         ///< s
  double distance = 0.0;     ///< chord |site - X|, m
  double diameter = 0.0;     ///< m
  int bin = 0;
  double eps_x = 0.0;        ///< peak eps at X (mean-normalised)
  double eps_0 = 0.0;        ///< peak eps at the impact point (inf if sigma = 0)
  double ratio = 0.0;        ///< eps_x / eps_0 (0 if eps_0 is infinite)
};
struct ImpactPointRatios {
  std::string reference;     ///< "impact-point" | "self-at-X"
  std::vector<ImpactPointRatio> rows;
};
/// For the impacts with time < until (s), at most max_impacts of them (the earliest).
ImpactPointRatios impact_point_ratios(const HistoryConfig& c, const std::vector<Impact>& impacts,
                                      const std::vector<ImpactLoad>& loads, double until, std::size_t max_impacts = 5000);

using ProgressFn = std::function<void(long done, long total)>;

/// Builds the loading model for the config (make_patch_signal with the body, K, f, Q, sigma, X).
std::unique_ptr<diffusion::PatchSignal> make_loading(const HistoryConfig& c);
/// The shaking setup (with N resolved) for the config and its loading model.
ShakingSetup shaking_setup(const HistoryConfig& c, const diffusion::PatchSignal& loading);

HistoryResult run_history(const HistoryConfig& config, const ProgressFn& progress = {});

/// The shaking schedule of history k of r's ensemble (0 <= k < c.histories), built as run_history
/// builds history 0's (r.schedule, which k = 0 returns): history k's impacts (seed
/// r.ensemble[k].seed) and loads, with the ensemble's one Gamma_eq (r.gamma_eq).  The run shakes
/// a bin with each of them (docs/pipeline.md, ensembles).  RunError if k is out of range.
ShakingSchedule member_schedule(const HistoryConfig& c, const HistoryResult& r, int k);

/// One history sampled and loaded (what each ensemble member does).
struct LoadedHistory {
  std::vector<Impact> impacts;
  std::vector<ImpactLoad> loads;
  HistoryTotals totals;
};
LoadedHistory sample_and_load(const HistoryConfig& c, const HistorySpec& spec, const diffusion::PatchSignal& loading,
                              const ShakingSetup& shaking, std::uint64_t seed);

/// D_min, D_c, D_max against the body's size (fig:grancompetentB): the config's body scaled to
/// each diameter (axes, patch and collision radius by D/D_ref, D_ref = 2 R; g by D/D_ref if
/// scale_gravity; f by D_ref/D if scale_frequency, as eq. 2.13 gives for a fixed v_p).
struct SizeSweepRow {
  double body_diameter = 0.0, d_min = 0.0, d_cut = 0.0, d_max = 0.0, gravity = 0.0, frequency = 0.0;
};
std::vector<SizeSweepRow> limits_against_size(const HistoryConfig& c, const std::vector<double>& diameters,
                                              bool scale_gravity = true, bool scale_frequency = true);

}  // namespace rubblequake::history
