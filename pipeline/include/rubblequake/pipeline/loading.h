#pragma once
// The loading model "fem-table" (docs/pipeline.md, "Caches"): the reciprocity transfer table of a
// mesh at the patch, computed by one finite-element solve and cached under the hash of its inputs,
// then read as "table:FILE".  make_patch_signal("fem-table:ellipsoid[:H]", spec) meshes the body's
// ellipsoid at size H (40 m by default; H/8 within 3 sigma of the patch); "fem-table:MESH.msh"
// takes a Gmsh mesh.  `rubblequake run` and `rubblequake history --loading fem-table:...` share the
// same cache entries.  No deal.II here.
#include <string>

namespace rubblequake::pipeline {

/// Adds "fem-table" to the PatchSignal registry (diffusion/patch_signal.h), caching meshes and
/// tables in `cache_dir`.  A program calls it once before make_patch_signal (a registration in a
/// static library would be dropped by the linker); calling it again replaces the cache directory.
void register_fem_table_patch_signal(const std::string& cache_dir = "runs/cache");

}  // namespace rubblequake::pipeline
