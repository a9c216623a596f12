#include "gmsh_session.h"

#include <gmsh.h>

#include <cstdlib>

namespace rubblequake::meshes::detail {
namespace {
std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}

// Finalises Gmsh when the process exits (static destruction), after every user is done.
struct GmshRuntime {
  GmshRuntime() {
    gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
    gmsh::option::setNumber("General.Terminal", 0);  // no chatter on stdout
    gmsh::option::setNumber("General.Verbosity", 1);  // errors only, into the logger
  }
  ~GmshRuntime() { gmsh::finalize(); }
};
}  // namespace

GmshLock::GmshLock() : lock_(gmsh_mutex()) {
  static GmshRuntime runtime;  // initialised once, under the lock, on first use
  (void)runtime;
  gmsh::clear();
}

GmshLock::~GmshLock() {
  try {
    gmsh::clear();
  } catch (...) {
  }
}

}  // namespace rubblequake::meshes::detail
