#include "rubblequake/pipeline/artifact_store.h"

#include <unistd.h>

#include <atomic>
#include <system_error>

#include "rubblequake/core/content_key.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/output/output.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

ArtifactStore::ArtifactStore(fs::path root) : root_(std::move(root)) {}

fs::path ArtifactStore::path(const std::string& kind, const std::string& inputs, const std::string& suffix) const {
  const bool ok = !kind.empty() && kind.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-") ==
                                       std::string::npos;
  if (!ok) throw InputError("artifact kind", "'" + kind + "'", "letters, digits and '-'");
  return root_ / (kind + "-" + content_key(inputs) + suffix);
}

bool ArtifactStore::has(const std::string& kind, const std::string& inputs, const std::string& suffix) const {
  return fs::exists(path(kind, inputs, suffix));
}

ArtifactStore::Commit ArtifactStore::commit(const std::string& kind, const std::string& inputs, const std::string& suffix,
                                            const std::function<void(const fs::path& tmp)>& make) const {
  Commit c;
  c.path = path(kind, inputs, suffix);
  if (fs::exists(c.path)) return c;
  fs::create_directories(root_);
  // Unique to the process and the call; hidden, and keeping the suffix (Gmsh, HDF5 choose their
  // format by it).
  static std::atomic<long> calls{0};
  const fs::path tmp = root_ / (".tmp-" + c.path.stem().string() + "-" + std::to_string(::getpid()) + "-" +
                                std::to_string(calls++) + suffix);
  std::error_code ec;
  try {
    make(tmp);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp)) throw RunError("artifact store: making " + c.path.filename().string() + " wrote nothing");
  // One step that fails if the entry exists: rename for a directory (onto a non-empty directory
  // it fails), a hard link for a file (rename would replace an entry another writer made).
  if (fs::is_directory(tmp))
    fs::rename(tmp, c.path, ec);
  else
    fs::create_hard_link(tmp, c.path, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove_all(tmp, ignore);
    if (fs::exists(c.path)) return c;  // another writer was first: its entry stays
    throw RunError("artifact store: cannot commit " + c.path.string() + ": " + ec.message());
  }
  if (!fs::is_directory(c.path)) fs::remove(tmp, ec);
  c.made = true;
  output::write_file_atomically(c.path.string() + ".inputs", inputs + "\n");
  return c;
}

std::string bed_inputs(const std::string& preparation_inputs, int ranks) {
  return preparation_inputs + " | ranks=" + std::to_string(ranks) + " | format=2";
}

}  // namespace rubblequake::pipeline
