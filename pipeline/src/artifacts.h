#pragma once
// The run's cached artifacts (docs/pipeline.md, "Caches"): the built-in ellipsoid's mesh, the
// transfer tables of History/Loading = fem-table:..., and prepared beds, each under the key of
// its canonical inputs in one rubblequake::pipeline::ArtifactStore (artifact_store.h: atomic
// commits, safe for concurrent writers).
// Internal to the pipeline.
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "ranks.h"
#include "rubblequake/core/vec3.h"
#include "rubblequake/dem/options.h"
#include "rubblequake/diffusion/parameters.h"

namespace rubblequake::pipeline {

/// History/Loading = fem-table:ellipsoid[:H]: the mesh size H (default 40 m), or nothing if
/// `loading` names a mesh file.  InputError(History/Loading) for a malformed size.
std::optional<double> builtin_ellipsoid_size(const std::string& loading);

/// The mesh of the built-in ellipsoid of full axes `axes`, size h and h/8 within 3 sigma of the
/// patch, generated once into the cache (rank 0) and shared by every rank.  Returns its path.
std::string cached_ellipsoid_mesh(const Vec3& axes, double h, double sigma, const Vec3& patch,
                                  const std::filesystem::path& cache_dir, std::ostream& log, const Ranks& ranks);

/// The reciprocity transfer table of `mesh` at `patch` (one FEM solve, as `rubblequake
/// transfer-table`, distributed over every rank), cached under a key that hashes every input of
/// the solve (the mesh file's bytes, K, f, Q, sigma, the patch, the solver options).  Returns its
/// path; `reused` says whether the cache had it.
std::string cached_transfer_table(const std::string& mesh, const diffusion::DiffusionParameters& diffusion_params,
                                  const Vec3& patch, double body_length, const std::optional<Vec3>& curved_axes,
                                  const std::filesystem::path& cache_dir, bool& reused, std::ostream& log,
                                  const Ranks& ranks);

/// A prepared bed in the cache (ArtifactStore, kind "bed"): CACHE/bed-KEY/ (bed.json +
/// bed.restart), KEY the hash of bed_inputs(): every input of the preparation and the group's
/// rank count.
struct BedCacheEntry {
  std::filesystem::path dir;
  std::filesystem::path cache;
  std::string inputs;  ///< the canonical inputs (kept beside the entry as bed-KEY.inputs)
};
BedCacheEntry bed_cache_entry(const dem::DemParameters& bed_params, int ranks_per_member,
                              const std::filesystem::path& cache_dir);
/// Whether the entry holds a bed (dem::check_bed_files).
bool bed_cache_has(const BedCacheEntry& entry);
/// Commits the bed files of `bed_dir` as the entry (atomically; two runs that prepared the same
/// bed keep the first).
void bed_cache_store(const BedCacheEntry& entry, const std::filesystem::path& bed_dir);
/// Copies the regular files of `from` into `to` (created).
void copy_bed_files(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace rubblequake::pipeline
