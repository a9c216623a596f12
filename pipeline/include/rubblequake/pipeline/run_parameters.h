#pragma once
// Parameter files (.prm, deal.II ParameterHandler syntax, as in ASPECT).  Each stage declares,
// parses and stores its own subsections beside its value types (rubblequake/core/parameters.h,
// rubblequake/diffusion/parameters.h, ...; the run's own entries are declared here), and the
// stages are found through the registry of rubblequake/pipeline/stage_parameters.h.  Every default comes from the
// value types.  `rubblequake --print-parameters` and the run's parameters.prm are printed from
// the handler itself.  Unknown or malformed entries are InputErrors.  No deal.II here.
//
// A run is: read_parameters(file) -> resolve_frequency(p) (the explicit step that may run the
// modal stage's FEM eigen-solve) -> the job -> write_parameters(p) (reads back to the same p).
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/diffusion/parameters.h"
#include "rubblequake/diffusion/shaking.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/history/history.h"
#include "rubblequake/modal/material.h"

namespace dealii {
class ParameterHandler;
}

namespace rubblequake {
class Hdf5File;
}

namespace rubblequake::pipeline {

struct RunParameters {
  // core: Body, Seismic properties, Impactor
  Body body;  ///< axes are FULL lengths
  SeismicProperties seismic;
  Impactor impactor;  ///< velocity = seismic.impact_velocity
  // diffusion: Cuboid, Source, Signal/Fall-off fraction
  diffusion::CuboidChoice cuboid_choice = diffusion::DiffusionStageParameters{}.cuboid_choice;
  double source_width = diffusion::DiffusionStageParameters{}.source_width;  ///< sigma, m
  diffusion::EnergyNormalisation normalisation = diffusion::DiffusionStageParameters{}.normalisation;
  double surface_density = diffusion::DiffusionStageParameters{}.surface_density;  ///< rho_a, kg/m^3
  double fall_off_fraction = diffusion::DiffusionStageParameters{}.fall_off_fraction;
  // run: Seismic properties/Frequency choice, Poisson ratio; Signal/Receiver, Impact offset; Output
  std::string receiver = "X2";
  double impact_offset = 50.0;  ///< m east of the receiver (fig:signature)
  /// Where the seismic frequency f comes from (eq. 2.14): "paper" (Seismic frequency as given),
  /// "lamb-equal-volume" or "fem-breathing" (modal stage, from v_p, Poisson ratio and the body).
  std::string frequency_choice = "paper";
  double poisson = modal::default_poisson_ratio;  ///< "Poisson ratio", nu (modal/material.h)
  /// After resolve_frequency: the choice that produced seismic.frequency ("" if given directly).
  std::string frequency_resolved_from;
  std::string output_directory = "runs/default";
  bool figures = true;
  /// Run/Beds: beds of the run's ensemble (bed b seeded Regolith bin/Bed/Seed + b); the members are
  /// History/Histories x beds.
  int beds = 1;
  /// Subsection "Gravity" (rubblequake::gravity, rq_gravity_prm): the one gravity choice of the
  /// run and the history.  constant_value is Body/Surface gravity (kept equal by read_parameters
  /// and apply_gravity_option).
  gravity::GravityChoice gravity;
  /// Subsection "History" (declared and parsed by rubblequake::history, rq_history_prm).
  history::HistoryConfig history;
  /// The History entries as read (written back into the run's parameters.prm).
  std::vector<std::pair<std::string, std::string>> history_entries;

  diffusion::Cuboid cuboid() const { return diffusion::cuboid_for(body, cuboid_choice); }
  diffusion::DiffusionParameters diffusion_parameters() const;
  diffusion::ShakingModel shaking_model() const;  ///< with N = 1 (conserving)
  /// g at a body-frame surface point under the Gravity choice, m/s^2 (constant: Body/Surface
  /// gravity; local: |g_eff| or |g| of the body's ellipsoid there).
  double gravity_at(const Vec3& body_frame_point) const { return gravity.at(body, body_frame_point); }
  /// The history stage's GravityModel for this choice (local: a function of the point).
  history::GravityModel history_gravity() const;
};

/// A --gravity option (constant | constant:VALUE | local | local:no-spin) applied to p:
/// "constant" keeps Body/Surface gravity, "constant:VALUE" sets it to VALUE.  InputError(option).
void apply_gravity_option(RunParameters& p, const std::string& text, const std::string& option = "--gravity");

/// The run's own entries (registered as the stage "run").
void declare_run_parameters(dealii::ParameterHandler& prm);

/// Reads a .prm file ("" gives the built-in defaults).  InputError on unknown entries, bad
/// values or an unreadable file.  The frequency is not resolved here.
RunParameters read_parameters(const std::string& file);
/// The same, with declarations of its own: `declare_extra` declares (or re-declares, with other
/// defaults) entries in the same handler before the file is read, `parse_extra` reads them after
/// the registered stages.  The run re-declares "Regolith bin" with its preset's defaults (the
/// registry holds them with the defaults of the run's default preset, laptop).
using HandlerFn = std::function<void(dealii::ParameterHandler&)>;
RunParameters read_parameters(const std::string& file, const HandlerFn& declare_extra, const HandlerFn& parse_extra);
/// The history stage's configuration from the run's parameters (body, seismic properties, the
/// diffusion entries and the gravity at the patch copied in; "cuboid" resolved to the cuboid
/// choice).  `rubblequake history` and `rubblequake run` both use it.
history::HistoryConfig history_config(const RunParameters& p);
/// Resolves Frequency choice into Seismic frequency (Lamb's equal-volume sphere, or the FEM
/// breathing mode of the ellipsoid, ~15 s; a line on `log` says which), then sets the choice to
/// "paper" so that the parameters written afterwards reproduce the run.
void resolve_frequency(RunParameters& p, std::ostream& log);
/// Every parameter with its default, allowed values and meaning (a valid parameter file).
void print_parameters(std::ostream& out);
/// The parameters actually used (for the run directory), in the same form.  `store_extra` runs
/// after the registered stages' values are set: the run re-declares "Regolith bin" with its
/// preset's defaults and sets the bin's values there (dem::store_parameters).
void write_parameters(const RunParameters& p, std::ostream& out, const HandlerFn& store_extra = {});

/// The unit an entry's documentation names ("..., m (..." or "... in m"), "" for none.
std::string unit_from_doc(const std::string& doc);
/// A parameters.prm text into an HDF5 file: /parameters/<Subsection>/... groups, each entry an
/// attribute (number, array of numbers or string) with "<Entry> units" where it has a unit, and
/// the whole text as the root attribute "parameters.prm" (docs/schedule-format.md).
void write_parameters_hdf5(Hdf5File& h5, const std::string& prm_text);

}  // namespace rubblequake::pipeline
