// Bed preparation (random insertion, settling, rotation about y, resettling, g_A), the measured
// depth and packing, and saving/loading the bed (restart + description), with bad beds refused.
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {

// A small bed: 240 fines, 2 M, no L in 2 m x 2 m (about 0.75 m deep at packing 0.6).
DemParameters small_bed() { return rq_test::small_bed(240, 2, 0, 2.0, 10.0); }

// One prepared bed shared by the tests of this file (preparing takes a few seconds).
const fs::path& prepared() {
  static fs::path dir;
  if (dir.empty()) {
    dir = rq_test::fresh_dir("prepared");
    Bin bin(small_bed(), dir.string());
    bin.prepare();
  }
  return dir;
}
}  // namespace

TEST(DemBed, PreparedBedHasARandomPackingAndAConsistentDepth) {
  Bin bin(small_bed(), rq_test::fresh_dir("load1").string());
  const BedDescription b = bin.load_bed(prepared().string());
  EXPECT_EQ(b.counts[0], 240);
  EXPECT_EQ(b.counts[1], 2);
  EXPECT_EQ(b.counts[2], 0);
  // Random packings of frictional (mu = 0.7) polydisperse spheres lie between random loose
  // (~0.55) and random close (~0.64) packing; a wall-bounded 2 m bed of 240 grains, +-0.05.
  EXPECT_GT(b.packing_core, 0.50);
  EXPECT_LT(b.packing_core, 0.66);
  // The depth and bulk packing hold the solid volume: A h phi_bulk = V_solid within 8 % (the
  // surface layer's roughness is split between the two by the half-packing criterion).
  EXPECT_NEAR(4.0 * b.surface * b.packing_bulk / b.solid_volume, 1.0, 0.08);
  // Depth near V_solid / (A * 0.6) = 0.75 m.
  EXPECT_NEAR(b.surface, b.solid_volume / (4.0 * 0.6), 0.2);
  EXPECT_GT(b.prep_steps, 0);
  EXPECT_DOUBLE_EQ(b.gravity, 8.5e-5);
}

TEST(DemBed, LoadedBedIsAtRestAndMeasuresAsDescribed) {
  Bin bin(small_bed(), rq_test::fresh_dir("load2").string());
  const BedDescription b = bin.load_bed(prepared().string());
  const Metrics m = bin.measure();
  EXPECT_NEAR(m.surface, b.surface, 1e-9);  // the same positions, the same measurement
  EXPECT_LT(bin.ke_ratio(9.81), 1e-12);     // velocities were zeroed before saving
  // No grain below the wall or overlapping it by more than 1 % of a fine's radius.
  const auto x = bin.lammps().gather("x", 3), r = bin.lammps().gather("radius", 1);
  for (size_t i = 0; i < r.size(); ++i) EXPECT_GT(x[3 * i + 2] - r[i], -0.00125);
}

// A bed of fines alone has no z-COM(M) (NaN, written as null in bed.json): it is saved, loaded
// and measured like any other (it used to be refused on loading, "type must be number, but is null").
TEST(DemBed, ABedWithoutBouldersLoadsAndMeasures) {
  const DemParameters p = rq_test::small_bed(60, 0, 0, 1.2, 8.0);
  const fs::path dir = rq_test::fresh_dir("fines-only");
  {
    Bin bin(p, dir.string());
    const BedDescription b = bin.prepare();
    EXPECT_TRUE(std::isnan(b.zcom_medium));
  }
  Bin bin(p, rq_test::fresh_dir("fines-only-load").string());
  const BedDescription b = bin.load_bed(dir.string());
  EXPECT_EQ(b.counts[0], 60);
  EXPECT_EQ(b.counts[1] + b.counts[2], 0);
  EXPECT_TRUE(std::isnan(b.zcom_medium));
  const Metrics m = bin.measure();
  EXPECT_NEAR(m.surface, b.surface, 1e-9);
  EXPECT_EQ(m.medium_upper + m.large_upper, 0);
}

// A bed is handed over at rest at g_A (its KE ratio below Settle KE threshold, recorded in
// bed.json), or the preparation fails and names the time cap: with Final relax time shorter than
// the first quenches (4 contact times per gravity step, 0.8 s for the seven steps of this bed) the
// descent cannot end at rest.
TEST(DemBed, BedIsAtRestAtGaOrThePreparationFails) {
  {
    Bin bin(small_bed(), rq_test::fresh_dir("rest1").string());
    const BedDescription b = bin.load_bed(prepared().string());
    EXPECT_GE(b.prep_ke_ratio, 0.0);
    EXPECT_LT(b.prep_ke_ratio, small_bed().shake.settle_ke_threshold);
  }
  DemParameters p = small_bed();
  p.prep.final_relax_time = 1e-3;
  p.shake.settle_ke_threshold = 1e-12;  // far below what four quenches per step leave
  Bin bin(p, rq_test::fresh_dir("rest2").string());
  try {
    bin.prepare();
    FAIL() << "a bed still moving at its time cap was handed over";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("not at rest"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Final relax time"), std::string::npos) << e.what();
  }
}

// Softened contacts (Stiffness scale 0.01, the settling contacts kept at the unscaled 100 K by
// Stiffness factor 10^4): taking the working contacts at the preparation's Earth gravity, their
// step (from the contact time at v_ref, 6.3 times K's) cannot follow the load of the bed, and
// grains go through the wall; with Switch gravity = g x 0.01 the gravity is lowered on the settling
// contacts first and the working contacts take over where their overlap under the bed's weight is
// that of K at g.  Every grain is kept, the bed is at rest, and no grain sinks into the wall by
// more than the 1 % of a fine's radius the K bed above keeps.
TEST(DemBed, SoftContactsTakeOverAtTheSwitchGravityOrLoseGrainsAtEarthGravity) {
  DemParameters p = small_bed();
  p.contact.stiffness_scale = 0.01;
  p.prep.stiffness_factor = 1e4;
  {
    Bin bin(p, rq_test::fresh_dir("soft1").string());
    try {
      bin.prepare();
      FAIL() << "K/100 working contacts at Earth gravity kept every grain";
    } catch (const RunError& e) {
      EXPECT_NE(std::string(e.what()).find("lost"), std::string::npos) << e.what();
    }
  }
  p.prep.switch_gravity = 0.01 * p.prep.gravity;
  Bin bin(p, rq_test::fresh_dir("soft2").string());
  const BedDescription b = bin.prepare();
  EXPECT_EQ(b.counts[0], 240);
  EXPECT_EQ(b.counts[1], 2);
  EXPECT_LT(b.prep_ke_ratio, p.shake.settle_ke_threshold);
  const auto x = bin.lammps().gather("x", 3), r = bin.lammps().gather("radius", 1);
  ASSERT_EQ(r.size(), 242u);
  for (size_t i = 0; i < r.size(); ++i) EXPECT_GT(x[3 * i + 2] - r[i], -0.00125);
  // Outside [final gravity, preparation gravity] (0 aside) it is refused before any work.
  for (double bad : {2 * p.prep.gravity, 0.5 * p.prep.final_gravity}) {
    DemParameters q = p;
    q.prep.switch_gravity = bad;
    EXPECT_THROW(q.validate(), InputError) << bad;
  }
}

TEST(DemBed, DifferentSeedsGiveDifferentBeds) {
  DemParameters p = small_bed();
  p.bed.seed = 7;
  p.prep.rotate = false;
  Bin a(p, rq_test::fresh_dir("seed7").string());
  a.prepare();
  Bin b(small_bed(), rq_test::fresh_dir("load3").string());
  b.load_bed(prepared().string());
  const auto xa = a.lammps().gather("x", 3), xb = b.lammps().gather("x", 3);
  double diff = 0.0;
  for (size_t i = 0; i < xa.size(); ++i) diff = std::max(diff, std::abs(xa[i] - xb[i]));
  EXPECT_GT(diff, 0.1);
}

TEST(DemBed, MissingForeignAndMismatchedBedsAreInputErrors) {
  {
    Bin bin(small_bed(), rq_test::fresh_dir("bad1").string());
    EXPECT_THROW(bin.load_bed(rq_test::fresh_dir("empty").string()), InputError);  // no bed.json
  }
  {
    const fs::path d = rq_test::fresh_dir("foreign");
    fs::copy_file(prepared() / "bed.json", d / "bed.json");
    std::ofstream(d / "bed.restart") << "not a restart\n";
    Bin bin(small_bed(), rq_test::fresh_dir("bad2").string());
    EXPECT_THROW(bin.load_bed(d.string()), InputError);
  }
  {
    const fs::path d = rq_test::fresh_dir("notabed");
    std::ofstream(d / "bed.json") << "{\"format\": \"something-else\"}\n";
    Bin bin(small_bed(), rq_test::fresh_dir("bad3").string());
    EXPECT_THROW(bin.load_bed(d.string()), InputError);
  }
  {
    DemParameters p = small_bed();
    p.bed.box_x = 3.0;
    Bin bin(p, rq_test::fresh_dir("bad4").string());
    EXPECT_THROW(bin.load_bed(prepared().string()), InputError);  // box differs
  }
}

TEST(DemBed, BedHigherThanTheBoxIsAnInputError) {
  DemParameters p = small_bed();
  p.bed.box_height = 2.0;  // the insertion column is ~2.6 m
  EXPECT_THROW(p.validate(), InputError);
  EXPECT_THROW(Bin(p, rq_test::fresh_dir("high").string()), InputError);
}

TEST(DemBed, PresetsHoldTheDocumentedCounts) {
  const DemParameters paper = preset("paper"), laptop = preset("laptop"), ci = preset("ci");
  EXPECT_EQ(paper.bed.classes[0].count, 50000);
  EXPECT_EQ(paper.bed.classes[1].count, 50);
  EXPECT_EQ(paper.bed.classes[2].count, 5);
  EXPECT_DOUBLE_EQ(paper.bed.box_x, 20.0);
  // laptop keeps tab-gs's volume fractions (95.37 / 2.57 / 2.06 %) to 0.01 %, and its depth.
  auto frac = [](const DemParameters& p, int c) {
    const auto& k = p.bed.classes;
    double tot = 0;
    for (const auto& g : k) tot += g.count * std::pow(g.diameter, 3);
    return k[c].count * std::pow(k[c].diameter, 3) / tot;
  };
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(frac(laptop, c), frac(paper, c), 1e-4);
  EXPECT_NEAR(laptop.bed.solid_volume() / (81.0), paper.bed.solid_volume() / 400.0, 0.05);
  EXPECT_NO_THROW(ci.validate());
  EXPECT_THROW(preset("huge"), InputError);
}
