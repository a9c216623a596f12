#pragma once
// The ensemble's groups of ranks (docs/pipeline.md, "Ensembles").  Internal to the pipeline.
//
// Under mpirun the world is split into groups of `ranks per member` ranks (MPI_Comm_split, as
// LAMMPS's multi-partition mode does); group g runs members g, g + groups, ... (round-robin by
// index), each with its own LAMMPS instance on the group's communicator.  Without a launcher
// (MPI not initialised here) there is one group of one rank and LAMMPS takes MPI_COMM_WORLD.
#include <mpi.h>

#include <string>

namespace rubblequake::pipeline {

struct Ranks {
  bool mpi = false;
  int world_rank = 0, world_size = 1, group = 0, groups = 1, group_rank = 0, per_member = 1;
  MPI_Comm comm = MPI_COMM_NULL;
  int fortran_comm = -1;  ///< for dem::Bin; -1 = MPI_COMM_WORLD (one rank)
  void barrier() const;
  std::string broadcast(std::string s) const;  ///< rank 0's string on every rank
  int broadcast(int v) const;                  ///< rank 0's value on every rank
  void group_barrier() const;
  int group_broadcast(int v) const;  ///< the group's rank 0's value on the group
};

/// InputError("--ranks-per-member") unless per_member divides the world (1 without mpirun).
Ranks split_ranks(int per_member);
/// The world as one group (rank 0 decides and writes shared files; every rank takes part in a
/// distributed solve), without splitting a communicator.
Ranks world_ranks();

}  // namespace rubblequake::pipeline
