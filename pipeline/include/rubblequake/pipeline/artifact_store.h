#pragma once
// One store for everything a run computes once and reuses: meshes, transfer tables, prepared beds
// (docs/pipeline.md, "Caches").  An entry is named by its kind and the key of its canonical
// inputs (rubblequake/core/content_key.h): ROOT/<kind>-<KEY><suffix>, a file or a directory, with
// its inputs beside it in ROOT/<kind>-<KEY><suffix>.inputs.  Nobody builds a key string by hand:
// a caller describes the inputs as one canonical text, and the store hashes it.
//
// Commits are atomic and safe for concurrent writers (several processes filling one store): the
// content is made in a temporary unique to the process and the call, then moved into place in
// one step that fails if the entry exists.  A reader sees a whole entry or none; when two writers
// make the same entry, the first one's stays and the other's is dropped.  Ranks: the store does no
// MPI; the pipeline commits on one rank and broadcasts (pipeline/src/artifacts.cpp).
//
// No deal.II, LAMMPS or MPI in this header.
#include <filesystem>
#include <functional>
#include <string>

namespace rubblequake::pipeline {

class ArtifactStore {
 public:
  explicit ArtifactStore(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  /// The entry's path, ROOT/<kind>-<content_key(inputs)><suffix> (suffix e.g. ".h5", or "" for a
  /// directory entry).  `kind`: letters, digits and '-' only; InputError otherwise.
  std::filesystem::path path(const std::string& kind, const std::string& inputs, const std::string& suffix = "") const;
  /// Whether the entry is there (a committed entry is always whole).
  bool has(const std::string& kind, const std::string& inputs, const std::string& suffix = "") const;

  struct Commit {
    std::filesystem::path path;  ///< the entry
    bool made = false;           ///< this call made it (false: it was there, or another writer was first)
  };
  /// The entry, made if absent: `make(tmp)` writes the content at `tmp` (a file, or a directory it
  /// creates), which the store then moves into place, with the inputs beside it.  If `make` throws,
  /// its temporary is removed and the exception passes on; the store is unchanged.
  Commit commit(const std::string& kind, const std::string& inputs, const std::string& suffix,
                const std::function<void(const std::filesystem::path& tmp)>& make) const;

 private:
  std::filesystem::path root_;
};

/// The canonical inputs of a prepared bed: every input of the preparation
/// (`preparation_inputs`, dem::preparation_inputs of the bed's parameters) and the rank count of
/// its group (a bed prepared on other ranks differs in its last digits).  Kind "bed", a directory
/// entry (bed.json, bed.restart).
std::string bed_inputs(const std::string& preparation_inputs, int ranks);

}  // namespace rubblequake::pipeline
