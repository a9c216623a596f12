#include "artifacts.h"


#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "rubblequake/core/content_key.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/output/output.h"
#include "rubblequake/pipeline/artifact_store.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/pipeline/loading.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {
namespace {
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::string cached_transfer_table(const std::string& mesh, const diffusion::DiffusionParameters& diffusion_params,
                                  const Vec3& patch, double body_length, const std::optional<Vec3>& curved_axes,
                                  const fs::path& cache_dir, bool& reused, std::ostream& log, const Ranks& ranks) {
  diffusion::fem::FemOptions opt;
  opt.curved_axes = curved_axes;  // the built-in ellipsoid: its quadratic (curved) boundary
  // The table must end on the plateau eps = exp(-lambda t) (the loading model checks it): the
  // slowest diffusive mode across the body's longest axis L decays as exp(-pi^2 K t / L^2), so
  // T = 10 L^2 / K leaves it at exp(-99); at least 200 s (as test_transfer_cli's small body).
  opt.end_time = std::max(200.0, 10.0 * body_length * body_length / diffusion_params.diffusivity);
  opt.samples_per_decade = 20;
  std::ostringstream inputs;
  inputs.precision(17);
  inputs << "K=" << diffusion_params.diffusivity << " f=" << diffusion_params.frequency << " Q=" << diffusion_params.quality
         << " sigma=" << diffusion_params.source_width << " patch=" << patch[0] << "," << patch[1] << "," << patch[2]
         << " end=" << opt.end_time << " spd=" << opt.samples_per_decade << " degree=" << opt.degree
         << " solver=" << opt.linear_solver << " rtol=" << opt.relative_tolerance << " atol=" << opt.absolute_tolerance
         << " format=2";  // 2: quadratic tables
  if (curved_axes) inputs << " curved=" << (*curved_axes)[0] << "," << (*curved_axes)[1] << "," << (*curved_axes)[2];
  // The mesh enters by the key of its bytes: a table is the table of that mesh, wherever it lies.
  inputs << " mesh=" << content_key(read_text(mesh));
  const ArtifactStore store(cache_dir);
  const fs::path file = store.path("transfer", inputs.str(), ".h5");
  reused = ranks.broadcast(ranks.world_rank == 0 && fs::exists(file) ? 1 : 0) != 0;
  if (reused) {
    log << "transfer table: reusing " << file.string() << "\n";
    return file.string();
  }
  const diffusion::fem::FemDiffusion solver(mesh, diffusion_params, opt);
  log << "transfer table: solving on " << solver.n_dofs() << " DoFs (" << file.filename().string() << ")\n";
  diffusion::fem::TransferTable table = solver.transfer_table(patch);
  table.volume = solver.volume();
  if (ranks.world_rank == 0)
    store.commit("transfer", inputs.str(), ".h5",
                 [&](const fs::path& tmp) { diffusion::fem::save_transfer_table(table, tmp.string()); });
  ranks.barrier();
  return file.string();
}

// As cuboid_vs_ellipsoid_segregation, whose tables converge there to 0.36 % impact by impact
// from H = 40 m to 20 m (docs/fem-diffusion.md section 7c).
std::optional<double> builtin_ellipsoid_size(const std::string& loading) {
  const std::string name = "fem-table:ellipsoid";
  if (loading.rfind(name, 0) != 0 || (loading.size() > name.size() && loading[name.size()] != ':')) return std::nullopt;
  if (loading.size() == name.size()) return 40.0;
  const std::string v = loading.substr(name.size() + 1);
  char* end = nullptr;
  const double h = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(h > 0) || !std::isfinite(h))
    throw InputError("History/Loading", "'" + loading + "'", "fem-table:ellipsoid or fem-table:ellipsoid:H with a mesh size H > 0 m");
  return h;
}

std::string cached_ellipsoid_mesh(const Vec3& axes, double h, double sigma, const Vec3& patch, const fs::path& cache_dir,
                                  std::ostream& log, const Ranks& ranks) {
  const meshes::MeshSpec spec = meshes::ellipsoid_refined_near(axes, h, patch, h / 8, 3 * sigma);
  std::ostringstream in;
  in.precision(17);
  in << "ellipsoid axes=" << axes[0] << "," << axes[1] << "," << axes[2] << " h=" << h << " h0=" << h / 8
     << " radius=" << 3 * sigma << " near=" << patch[0] << "," << patch[1] << "," << patch[2] << " format=1";
  const ArtifactStore store(cache_dir);
  fs::path file;
  if (ranks.world_rank == 0) {
    meshes::MeshInfo info;
    const ArtifactStore::Commit c = store.commit("ellipsoid", in.str(), ".msh", [&](const fs::path& tmp) {
      info = meshes::generate_mesh(spec, tmp.string());
    });
    file = c.path;
    if (c.made)
      log << "built-in ellipsoid: meshed " << file.string() << " (" << info.n_tetrahedra << " tetrahedra)\n";
    else
      log << "built-in ellipsoid: reusing " << file.string() << "\n";
  }
  ranks.barrier();
  return store.path("ellipsoid", in.str(), ".msh").string();
}

BedCacheEntry bed_cache_entry(const dem::DemParameters& bed_params, int ranks_per_member, const fs::path& cache_dir) {
  BedCacheEntry e;
  e.inputs = bed_inputs(dem::preparation_inputs(bed_params), ranks_per_member);
  e.cache = cache_dir;
  e.dir = ArtifactStore(cache_dir).path("bed", e.inputs);
  return e;
}

bool bed_cache_has(const BedCacheEntry& entry) {
  try {
    dem::check_bed_files(entry.dir.string());
    return true;
  } catch (const InputError&) {  // no such entry (or not a bed)
    return false;
  }
}

void copy_bed_files(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from))
    if (e.is_regular_file()) fs::copy_file(e.path(), to / e.path().filename(), fs::copy_options::overwrite_existing);
}

void bed_cache_store(const BedCacheEntry& entry, const fs::path& bed_dir) {
  // Two runs that prepared the same bed: the first commit stays, the second copy is dropped.
  ArtifactStore(entry.cache).commit("bed", entry.inputs, "", [&](const fs::path& tmp) { copy_bed_files(bed_dir, tmp); });
}

void register_fem_table_patch_signal(const std::string& cache_dir) {
  diffusion::register_patch_signal(
      "fem-table",
      "finite-element transfer table, computed once and cached; argument: ellipsoid[:H] (the body's ellipsoid "
      "meshed at H m, 40 by default) or a Gmsh volume mesh",
      [cache_dir](const diffusion::LoadingSpec& spec, const std::string& argument) -> std::unique_ptr<diffusion::PatchSignal> {
        const std::string loading = "fem-table:" + argument;
        if (argument.empty())
          throw InputError("loading", "'fem-table' without an argument", "fem-table:ellipsoid[:H] or fem-table:MESH.msh");
        if (!(spec.diffusion.source_width > 0))
          throw InputError("Source/Width", "0 with the loading " + loading,
                           "> 0 m: the transfer table's finite-element solve needs a Gaussian source");
        const Ranks ranks = world_ranks();
        std::string mesh = argument;
        std::optional<Vec3> curved;
        if (const auto h = builtin_ellipsoid_size(loading)) {
          const meshes::MeshSpec m = meshes::ellipsoid_refined_near(spec.body.axes, *h, spec.patch, *h / 8, 3 * spec.diffusion.source_width);
          m.validate();
          meshes::require_fits_in_memory(m, "loading ('" + loading + "')", true);
          mesh = cached_ellipsoid_mesh(spec.body.axes, *h, spec.diffusion.source_width, spec.patch, cache_dir, std::cerr, ranks);
          curved = spec.body.axes;
        } else if (!fs::is_regular_file(mesh)) {
          throw InputError("loading", "no mesh file '" + mesh + "'", "fem-table:MESH.msh of an existing mesh, or fem-table:ellipsoid[:H]");
        }
        bool reused = false;
        diffusion::LoadingSpec table_spec = spec;
        table_spec.table_file =
            cached_transfer_table(mesh, spec.diffusion, spec.patch, std::max({spec.body.axes[0], spec.body.axes[1], spec.body.axes[2]}),
                                  curved, cache_dir, reused, std::cerr, ranks);
        return diffusion::make_table_patch_signal(table_spec);
      });
}

}  // namespace rubblequake::pipeline
