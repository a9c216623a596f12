// rubblequake transfer-table — one finite-element solve with the source at a patch gives, by
// reciprocity, the signal at the patch for an impact anywhere on the surface; saved as HDF5.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "output.h"
#include "signal_options.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"

namespace rubblequake::app {
namespace {

int run_transfer(const std::vector<std::string>& args) {
  using namespace diffusion;
  const DiffusionParameters dp;
  const fem::FemOptions fo;
  auto fmt = [](double v) { return format_number(v); };
  Options o("transfer-table",
            "transfer-table --mesh FILE.msh --patch x,y,z --source-width sigma --out TABLE.h5\n"
            "                   [--diffusivity K] [--frequency f] [--quality Q] [--end-time T]\n"
            "                   [--curved-axes A,B,C | --curved-ellipsoid a,b,c] [--json]",
            "Solves eq. 2.1 once by finite elements with a Gaussian source of width sigma at the patch\n"
            "(a surface point) and records eps at every surface vertex.  The operator is self-adjoint,\n"
            "so this is the signal AT the patch for an impact at each surface site: a reciprocity\n"
            "transfer table that a collisional history can evaluate for any number of impacts\n"
            "(TransferTable::epsilon / metrics; load_transfer_table reads the file; the loading model\n"
            "\"table:FILE\").  HDF5 layout: /sites, /triangles, /times, /values, /rates with units and\n"
            "the attributes of rubblequake/diffusion/transfer_table.h.");
  o.value("mesh", "FILE", "volume mesh (.msh), e.g. from `rubblequake mesh`")
      .value("patch", "x,y,z", "the patch X (a surface point of the mesh), m")
      .value("source-width", "sigma", "standard deviation of the Gaussian source, m (> 0)")
      .value("diffusivity", "K", "seismic diffusivity K_s, m^2/s", fmt(dp.diffusivity))
      .value("frequency", "f", "seismic frequency f, Hz", fmt(dp.frequency))
      .value("quality", "Q", "quality factor Q (> 0, or inf)", fmt(dp.quality))
      .value("end-time", "T", "last time solved, s (end on the plateau)", "1e5")
      .value("out", "FILE", "output file (.h5), written only when complete")
      .flag("json", "print one JSON object on stdout");
  declare_curved_options(o);
  if (!o.parse(args, std::cout)) return 0;
  for (const char* name : {"mesh", "patch", "source-width", "out"})
    if (!o.given(name)) throw InputError(std::string("--") + name, "is required", "see --help");
  DiffusionParameters p;
  p.diffusivity = o.number("diffusivity");
  p.frequency = o.number("frequency");
  p.quality = o.number("quality");
  p.source_width = o.number("source-width");
  require_positive("--diffusivity", p.diffusivity, "m^2/s");
  require_positive("--frequency", p.frequency, "Hz");
  if (!(p.quality > 0)) throw InputError("--quality", "got " + fmt(p.quality), "> 0, or inf");
  require_positive("--source-width", p.source_width, "m");
  fem::FemOptions opt;
  opt.end_time = o.number("end-time");
  opt.samples_per_decade = 20;
  require_positive("--end-time", opt.end_time, "s");
  opt.curved_axes = read_curved_options(o, std::cerr);
  const Vec3 patch = o.vec3("patch");
  auto with_dashes = [](const InputError& e) {
    const std::string name = e.parameter();
    return InputError(name.rfind("--", 0) == 0 ? name : "--" + name, e.problem(), e.allowed());
  };
  fem::TransferTable table;
  try {
    const fem::FemDiffusion solver(o.str("mesh"), p, opt);
    std::cerr << "rubblequake: transfer table on " << solver.n_dofs() << " DoFs (one solve)...\n";
    table = solver.transfer_table(patch);
    table.volume = solver.volume();  // the V of the normalisation, for the "table" loading model
  } catch (const InputError& e) {
    throw with_dashes(e);
  }
  fem::save_transfer_table(table, o.str("out"));
  if (o.is_set("json")) {
    nlohmann::ordered_json j;
    j["file"] = o.str("out");
    j["sites"] = table.sites.size();
    j["samples"] = table.times.size();
    j["dofs"] = table.stats.n_dofs;
    j["wall_seconds"] = table.stats.wall_seconds;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "wrote " << o.str("out") << ": " << table.sites.size() << " surface sites x " << table.times.size()
              << " samples (" << table.stats.n_dofs << " DoFs, " << fmt(table.stats.wall_seconds) << " s)\n";
  }
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("transfer-table",
                       "reciprocity table: the signal at a patch for impacts anywhere on the surface (FEM)",
                       run_transfer);

}  // namespace rubblequake::app
