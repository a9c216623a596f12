#pragma once
// rubblequake::pipeline — an ensemble of runs as a library type (docs/pipeline.md, "Ensembles").
//
// An ensemble of H histories x B beds has H B members; member m is history m / B shaking bed
// m % B, so its seeds (history seed from History/Seed and m / B, bed seed Regolith bin/Bed/Seed +
// m % B) are functions of m alone, never of the rank or group that runs it.  Under mpirun the
// ranks form groups of RunOptions::ranks_per_member, and group g of G runs members g, g + G, ...
// (round-robin).  A finished run hands its members' results back in memory (RunOutcome::members,
// on rank 0) as well as in DIR/member-NN/member.json, and read_members() reads them back from a
// run directory.
//
// No deal.II, LAMMPS, MPI or JSON library in this header.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "rubblequake/dem/bin.h"

namespace rubblequake::pipeline {

struct Member {
  int index = 0;    ///< m, 0 .. H B - 1
  int history = 0;  ///< m / B
  int bed = 0;      ///< m % B
  bool operator==(const Member& o) const { return index == o.index && history == o.history && bed == o.bed; }
};

class Ensemble {
 public:
  /// InputError("History/Histories" or "Run/Beds") unless both are at least 1.
  Ensemble(int histories, int beds);
  int histories() const { return histories_; }
  int beds() const { return beds_; }
  int size() const { return histories_ * beds_; }
  /// More than one member (a run of one member writes no member table).
  bool is_ensemble() const { return size() > 1; }
  /// Member m; std::out_of_range outside 0 .. size() - 1.
  Member member(int m) const;
  /// The members that group `group` of `groups` runs, in order: group, group + groups, ...
  /// (std::invalid_argument unless 0 <= group < groups).
  std::vector<Member> members_of_group(int group, int groups) const;
  /// "member-NN": member m's directory in the run directory, zero-padded to the width of the
  /// largest index (at least two digits), so the names sort in member order.
  std::string directory_name(int m) const;

 private:
  int histories_, beds_;
};

/// The series of one member that member.json keeps (the bin's metrics at its samples).
struct MemberSeries {
  std::vector<double> time, zcom_medium, zcom_large;
  std::vector<long> medium_upper, large_upper;
};

/// One member's result.  For an ensemble these are member.json's keys; for a single run, the
/// run's own (its one member is Member{0, 0, 0}).
struct MemberResult {
  Member member;
  long history_seed = -1;             ///< -1 where the run has one history (History/Seed is its seed)
  long bed_seed = 0;                  ///< Regolith bin/Bed/Seed + bed
  std::array<long, 3> grains{0, 0, 0};  ///< S, M, L in the bed before the shaking
  double bed_depth_m = 0.0;
  double zcom_medium_initial = std::nan(""), zcom_medium_final = std::nan(""), zcom_large_final = std::nan("");
  long medium_upper = 0, large_upper = 0;  ///< boulders in the upper layer at the end
  double wall_s = 0.0;                     ///< the member's wall time
  /// The shake result's keys (dem::shake_result_json): taps, stop, energy, steps, escapes; its
  /// series holds the first and the last sample only (the whole series is `series`).
  dem::ShakeResult shake;
  MemberSeries series;
};

struct Spread {
  double mean = 0.0;
  double std = 0.0;  ///< sample standard deviation (n - 1); 0 for one member
};

/// The spread across the members that result.json, members.csv and summary.md give.
struct EnsembleSpread {
  Spread m_upper;          ///< M in the upper layer at the end
  Spread l_upper;          ///< L in the upper layer at the end
  Spread zcom_m_end;       ///< z-COM(M)/depth at the end
  Spread zcom_m_change;    ///< its change over the run
  Spread energy_fraction;  ///< energy fraction delivered
};
EnsembleSpread spread_of(const std::vector<MemberResult>& members);

/// The ensemble's outcome in one sentence, the first line of its summary.md (a single run opens
/// with dem::outcome_sentence): how many members played their whole schedule (or which stop
/// ended the others), the loudest event played and whether it threw the bed (dem::tap_threw_bed
/// of its tap at the bin's `gravity`, m/s^2; 0: not known, and the sentence says only that the wall
/// out-accelerated gravity), and the change of z-COM(M)/depth and of the boulders in the upper
/// layer as mean +- sample std across members ("rose" / "sank" beyond 0.01 of the depth in the
/// mean, otherwise "no measurable change").
std::string ensemble_sentence(const std::vector<MemberResult>& members, const std::string& schedule_kind, int histories,
                              int beds, double gravity = 0.0);

/// The members of the finished ensemble run in `run_dir`, in member order, from its
/// member-NN/member.json (a single run's directory: RunError; it has no member files).
/// RunError naming the file when one is missing or not a member's JSON.
std::vector<MemberResult> read_members(const std::string& run_dir);

}  // namespace rubblequake::pipeline
