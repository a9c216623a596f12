#include "rubblequake/pipeline/run_parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/core/parameters.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/prm_visit.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/diffusion/parameters.h"
#include "rubblequake/gravity/parameters.h"
#include "rubblequake/history/parameters.h"
#include "rubblequake/modal/seismic_frequency.h"
#include "rubblequake/pipeline/pipeline.h"
#include "rubblequake/pipeline/stage_parameters.h"

namespace rubblequake::pipeline {
namespace {
using dealii::ParameterHandler;
namespace P = dealii::Patterns;

// The built-in stages, in pipeline order; a research code's own stage joins them through
// RQ_REGISTER_STAGE_PARAMETERS (stage_parameters.h).  Listed here rather than registered from
// files of their own: the installed rubblequake::pipeline is a static library, which would drop
// such files' registrations.
// "Regolith bin" with the defaults of the run's default preset (laptop; RunOptions::preset): a run
// at another preset re-declares the subsection with that preset's defaults.
void declare_bin_parameters(ParameterHandler& h) { dem::declare_parameters(h, dem::preset(kDefaultPreset)); }

std::vector<StageParameters>& registry() {
  static std::vector<StageParameters> r = {
      {10, "core", &rubblequake::declare_parameters},
      {15, "gravity", &rubblequake::gravity::declare_parameters},
      {20, "diffusion", &rubblequake::diffusion::declare_parameters},
      {40, "history", &rubblequake::history::declare_parameters},
      {60, "regolith bin", &declare_bin_parameters},
      {90, "run", &declare_run_parameters},
  };
  return r;
}

// The run's own entries, once (rubblequake/core/prm_visit.h): declaring, reading and storing
// them all walk this list.
template <class D, class F>
void visit_run_entries(D& d, F& f) {
  f.enter("Seismic properties");
  f("Frequency choice", d.frequency_choice, P::Selection("paper|lamb-equal-volume|fem-breathing"),
    "Source of f: paper (Seismic frequency), lamb-equal-volume (Lamb's breathing mode of the "
    "sphere with the body's volume, from P-wave speed and Poisson ratio) or fem-breathing (the "
    "finite-element breathing-like mode of the ellipsoid, ~15 s).  Resolved as the first step "
    "of the run.  See docs/modal.md.");
  f("Poisson ratio", d.poisson, P::Double(-0.999, 0.499),
    "Poisson ratio nu of the body for the modal frequency choices, -1 < nu < 0.5.");
  f.leave();
  f.enter("Signal");
  f("Receiver", d.receiver, P::Anything(),
    "Receiver: X1, X2, X3 (patch centres on the cuboid's faces) or x,y,z in m in the cuboid frame.");
  f("Impact offset", d.impact_offset, prm::ranged(physical::source_width),
    "Distance of the impact east (+x) of the receiver, m (fig:signature: 50 m).");
  f.leave();
  f.enter("Output");
  f("Directory", d.output_directory, P::Anything(),
    "Run directory (created; an earlier rubblequake run directory there is replaced).");
  f("Figures", d.figures, P::Bool(), "Write PNG figures (needs gnuplot).");
  f.leave();
  f.enter("Run");
  f("Beds", d.beds, P::Integer(1, 1000),
    "Number of beds of the run's ensemble: bed b (0, 1, ...) is prepared with Regolith bin/Bed/Seed "
    "+ b.  The ensemble's members are every pair (history, bed) of History/Histories x Beds; "
    "`rubblequake run` shakes a bin for each (docs/pipeline.md).");
  f.leave();
}

void print_handler(ParameterHandler& h, std::ostream& out, const std::map<std::string, std::string>& notes = {}) {
  prm::print_documented(h, out, notes);
}

void declare_all(ParameterHandler& h) { declare_all_parameters(h); }

}  // namespace

bool register_stage_parameters(const StageParameters& s) {
  registry().push_back(s);
  return true;
}

std::vector<StageParameters> stage_parameters() {
  std::vector<StageParameters> v = registry();
  std::stable_sort(v.begin(), v.end(), [](const StageParameters& a, const StageParameters& b) { return a.order < b.order; });
  return v;
}

void declare_all_parameters(ParameterHandler& h) {
  for (const auto& s : stage_parameters()) s.declare(h);
}

void declare_run_parameters(ParameterHandler& h) {
  const RunParameters d;
  prm::Declare f(h);
  visit_run_entries(d, f);
}

diffusion::DiffusionParameters RunParameters::diffusion_parameters() const {
  diffusion::DiffusionParameters d;
  d.diffusivity = seismic.diffusivity;
  d.frequency = seismic.frequency;
  d.quality = seismic.quality;
  d.source_width = source_width;
  return d;
}

diffusion::ShakingModel RunParameters::shaking_model() const {
  diffusion::ShakingModel m;
  m.volume = cuboid().volume();
  m.surface_density = surface_density;
  m.surface_gravity = body.surface_gravity;
  m.frequency = seismic.frequency;
  return m;
}

history::GravityModel RunParameters::history_gravity() const {
  history::GravityModel g;
  g.value = body.surface_gravity;
  if (gravity.model == gravity::GravityModel::Local) {
    g.choice = "local";
    g.local = [choice = gravity, b = body](const Vec3& x) { return choice.at(b, x); };
  }
  return g;
}

void apply_gravity_option(RunParameters& p, const std::string& text, const std::string& option) {
  const gravity::GravityChoice c = gravity::parse_gravity_choice(text, option);
  const bool bare_constant = c.model == gravity::GravityModel::Constant && text == "constant";
  p.gravity = c;
  if (c.model == gravity::GravityModel::Constant && !bare_constant) p.body.surface_gravity = c.constant_value;
  p.gravity.constant_value = p.body.surface_gravity;
}

RunParameters read_parameters(const std::string& file) { return read_parameters(file, {}, {}); }

history::HistoryConfig history_config(const RunParameters& p) {
  history::HistoryConfig c = p.history;
  c.body = p.body;
  c.seismic = p.seismic;
  c.impactor_density = p.impactor.density;
  c.source_width = p.source_width;
  c.surface_density = p.surface_density;
  c.normalisation = p.normalisation;
  c.gravity = p.history_gravity();
  c.load.fall_off_fraction = p.fall_off_fraction;
  if (c.loading == "cuboid") c.loading = "cuboid:" + diffusion::to_string(p.cuboid_choice);
  return c;
}

RunParameters read_parameters(const std::string& file, const HandlerFn& declare_extra, const HandlerFn& parse_extra) {
  ParameterHandler h;
  declare_all(h);
  if (declare_extra) declare_extra(h);
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) throw InputError("parameter file", "cannot read '" + file + "'", "a readable .prm file");
    try {
      h.parse_input(in, file);
    } catch (const std::exception& e) {
      throw prm::parse_error(e.what(), file, "parameter file", "entries listed by rubblequake --print-parameters");
    }
  }
  RunParameters p;
  const CoreParameters core = parse_parameters(h);
  p.body = core.body;
  p.seismic = core.seismic;
  p.impactor = core.impactor;
  const diffusion::DiffusionStageParameters dif = diffusion::parse_parameters(h);
  p.cuboid_choice = dif.cuboid_choice;
  p.source_width = dif.source_width;
  p.normalisation = dif.normalisation;
  p.surface_density = dif.surface_density;
  p.fall_off_fraction = dif.fall_off_fraction;
  {
    prm::Read f(h);
    visit_run_entries(p, f);
  }
  p.gravity = gravity::parse_parameters(h).choice;
  p.gravity.constant_value = p.body.surface_gravity;  // one constant g: Body/Surface gravity
  try {
    history::parse_parameters(h, p.history);
  } catch (const InputError& e) {
    throw InputError("History/" + e.parameter(), e.problem(), e.allowed());
  }
  p.history_entries = history::entry_values(h);
  if (parse_extra) parse_extra(h);
  return p;
}

void resolve_frequency(RunParameters& p, std::ostream& log) {
  if (p.frequency_choice == "paper") return;
  modal::SeismicFrequencyInputs in;
  in.paper_frequency = p.seismic.frequency;
  in.full_axes = {p.body.axes[0], p.body.axes[1], p.body.axes[2]};
  in.p_wave_speed = p.seismic.p_wave_speed;
  in.poisson = p.poisson;
  in.density = p.body.bulk_density;
  const auto choice = p.frequency_choice == "lamb-equal-volume" ? modal::FrequencyChoice::LambEqualVolume
                                                                : modal::FrequencyChoice::FemBreathing;
  if (choice == modal::FrequencyChoice::FemBreathing)
    log << "rubblequake: computing the FEM breathing mode of the body (about 15 s)\n";
  p.seismic.frequency = modal::seismic_frequency(choice, in);
  log << "rubblequake: seismic frequency f = " << format_number(p.seismic.frequency) << " Hz (" << p.frequency_choice
      << ")\n";
  p.frequency_resolved_from = p.frequency_choice;
  p.frequency_choice = "paper";
}

// The unit of a parameter, read from its documentation as print_handler writes it ("..., m (..."
// or "... in m"); "" for a dimensionless number, a count or an unstated unit.
std::string unit_from_doc(const std::string& doc) {
  static const std::regex unit(
      R"((?:,|\bin|\bIn)\s+(m\^2/s|m/s\^2|kg/m\^3|kg/s|J/kg|J s/kg|N/m|m/s|km\^-2 yr\^-1|1/m|1/s|Hz|Pa|YEARS|years|deg|s|m|J|kg)(?=[\s,.;:()]|$))");
  std::smatch m;
  if (!std::regex_search(doc, m, unit)) return "";
  const std::string u = m[1];
  return u == "YEARS" || u == "years" ? "yr" : u;
}

// run.h5's /parameters: one group per subsection, each entry an attribute of it (a number as a
// double, a list of numbers as a double array, anything else as a string) and its unit as the
// string attribute "<Entry> units" where the documentation names one; the whole parameters.prm
// as the root attribute "parameters.prm".  h5py reads them without parsing
// (docs/schedule-format.md, "run.h5").
void write_parameters_hdf5(Hdf5File& h5, const std::string& prm_text) {
  h5.attribute("/", "parameters.prm", prm_text);
  h5.group("/parameters");
  std::vector<std::string> path;
  std::string doc;
  std::istringstream in(prm_text);
  std::string line;
  auto trim = [](std::string t) {
    const auto a = t.find_first_not_of(" \t");
    if (a == std::string::npos) return std::string();
    return t.substr(a, t.find_last_not_of(" \t") - a + 1);
  };
  auto as_numbers = [](const std::string& v, std::vector<double>& out) {
    out.clear();
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto a = item.find_first_not_of(" \t");
      if (a == std::string::npos) return false;
      item = item.substr(a);
      char* end = nullptr;
      const double x = std::strtod(item.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (end == item.c_str() || *end != '\0') return false;
      out.push_back(x);
    }
    return !out.empty();
  };
  std::vector<std::string> made;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.rfind("# ", 0) == 0 && t.rfind("#   ", 0) != 0) {
      doc = t.substr(2);
      continue;
    }
    if (t.rfind("#", 0) == 0) continue;
    const auto hash = t.find('#');
    const std::string body = trim(hash == std::string::npos ? t : t.substr(0, hash));
    if (body.rfind("subsection ", 0) == 0) {
      path.push_back(trim(body.substr(11)));
    } else if (body == "end") {
      if (!path.empty()) path.pop_back();
    } else if (body.rfind("set ", 0) == 0 && body.find('=') != std::string::npos) {
      std::string group = "/parameters";
      for (const auto& part : path) group += "/" + part;
      if (std::find(made.begin(), made.end(), group) == made.end()) {
        h5.group(group);
        made.push_back(group);
      }
      const std::string name = trim(body.substr(4, body.find('=') - 4));
      const std::string value = trim(body.substr(body.find('=') + 1));
      std::vector<double> numbers;
      if (as_numbers(value, numbers)) {
        if (numbers.size() == 1 && value.find(',') == std::string::npos)
          h5.attribute(group, name, numbers[0]);
        else
          h5.attribute(group, name, numbers);
        const std::string u = unit_from_doc(doc);
        if (!u.empty()) h5.attribute(group, name + " units", u);
      } else {
        h5.attribute(group, name, value);
      }
      doc.clear();
    }
  }
}

void print_parameters(std::ostream& out) {
  ParameterHandler h;
  declare_all(h);
  out << "# rubblequake parameters: every entry with its default, allowed values and meaning.\n"
         "# This listing is itself a valid parameter file (rubblequake run --parameters FILE).\n"
         "# Units are SI.  Subsection Regolith bin shows the defaults of the preset " << kDefaultPreset << ";\n"
         "# rubblequake run --preset NAME (and shake --preset NAME --print-parameters) uses NAME's.\n";
  print_handler(h, out);
}

void write_parameters(const RunParameters& p, std::ostream& out, const HandlerFn& store_extra) {
  ParameterHandler h;
  declare_all(h);
  store_parameters(h, CoreParameters{p.body, p.seismic, p.impactor});
  diffusion::DiffusionStageParameters dif;
  dif.cuboid_choice = p.cuboid_choice;
  dif.source_width = p.source_width;
  dif.normalisation = p.normalisation;
  dif.surface_density = p.surface_density;
  dif.fall_off_fraction = p.fall_off_fraction;
  diffusion::store_parameters(h, dif);
  {
    prm::Store f(h);
    visit_run_entries(p, f);
  }
  gravity::store_parameters(h, gravity::GravityParameters{p.gravity});
  history::set_entry_values(h, p.history_entries);
  if (store_extra) store_extra(h);
  std::map<std::string, std::string> notes;
  if (!p.frequency_resolved_from.empty())
    notes["Seismic properties/Seismic frequency"] = "resolved from Frequency choice = " + p.frequency_resolved_from;
  out << "# Parameters of this rubblequake run, every entry with its default, allowed values and meaning;\n"
         "# rubblequake run --parameters on this file repeats the run.\n";
  print_handler(h, out, notes);
}

}  // namespace rubblequake::pipeline
