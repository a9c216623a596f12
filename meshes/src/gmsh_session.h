#pragma once
// Private: the process-wide Gmsh session.  Gmsh keeps global state, may be initialised only
// once per process and is not thread-safe, so every use goes through a GmshLock.
#include <mutex>

namespace rubblequake::meshes::detail {

/// Holds the Gmsh mutex for its lifetime; the first lock initialises Gmsh (quiet, no config
/// files) and registers gmsh::finalize for process exit.  Each user starts from an empty model
/// and clears it again when the lock is released.
class GmshLock {
 public:
  GmshLock();
  ~GmshLock();
  GmshLock(const GmshLock&) = delete;
  GmshLock& operator=(const GmshLock&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
};

}  // namespace rubblequake::meshes::detail
