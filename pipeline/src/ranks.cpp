#include "ranks.h"

#include "rubblequake/core/errors.h"

namespace rubblequake::pipeline {

void Ranks::barrier() const {
  if (mpi) MPI_Barrier(MPI_COMM_WORLD);
}
std::string Ranks::broadcast(std::string s) const {
  if (!mpi || world_size == 1) return s;
  int n = static_cast<int>(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  s.resize(static_cast<std::size_t>(n));
  MPI_Bcast(s.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  return s;
}
int Ranks::broadcast(int v) const {
  if (mpi && world_size > 1) MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v;
}
void Ranks::group_barrier() const {
  if (mpi) MPI_Barrier(comm);
}
int Ranks::group_broadcast(int v) const {
  if (mpi) MPI_Bcast(&v, 1, MPI_INT, 0, comm);
  return v;
}

Ranks world_ranks() {
  Ranks r;
  int init = 0;
  MPI_Initialized(&init);
  if (!init) return r;
  r.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &r.world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.world_size);
  r.comm = MPI_COMM_WORLD;
  r.group_rank = r.world_rank;
  r.per_member = r.world_size;
  return r;
}

Ranks split_ranks(int per_member) {
  Ranks r;
  r.per_member = per_member;
  int init = 0;
  MPI_Initialized(&init);
  if (!init) {
    if (per_member != 1)
      throw InputError("--ranks-per-member", std::to_string(per_member) + " without mpirun (one rank)",
                       "1, or run under mpirun -np N with N a multiple of it");
    return r;
  }
  r.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &r.world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.world_size);
  if (per_member < 1 || r.world_size % per_member != 0)
    throw InputError("--ranks-per-member", std::to_string(per_member) + " does not divide the " +
                     std::to_string(r.world_size) + " ranks", "a divisor of mpirun's -np");
  r.groups = r.world_size / per_member;
  r.group = r.world_rank / per_member;
  MPI_Comm_split(MPI_COMM_WORLD, r.group, r.world_rank, &r.comm);
  MPI_Comm_rank(r.comm, &r.group_rank);
  r.fortran_comm = static_cast<int>(MPI_Comm_c2f(r.comm));
  return r;
}

}  // namespace rubblequake::pipeline
