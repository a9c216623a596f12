// The command line: exit status 2 and one line naming the parameter for bad input, JSON output
// with the documented keys, and run directories that appear only when complete.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "support.h"

namespace fs = std::filesystem;

namespace {
using rq_test::Result;
Result run(const std::string& args) { return rq_test::run_rubblequake(args); }

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void expect_input_error(const std::string& args, const std::string& must_mention) {
  const Result r = run(args);
  EXPECT_EQ(r.status, 2) << args;
  EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("rubblequake: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(must_mention), std::string::npos) << args << " -> " << r.err;
  EXPECT_NE(r.err.find("allowed"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}
}  // namespace

TEST(CommandLine, VersionHelpAndParameters) {
  EXPECT_EQ(run("--version").status, 0);
  EXPECT_NE(run("--version").out.find("rubblequake 0."), std::string::npos);
  const Result h = run("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("signal"), std::string::npos);
  const Result sh = run("signal --help");
  EXPECT_EQ(sh.status, 0);
  EXPECT_NE(sh.out.find("--diffusivity"), std::string::npos);
  const Result p = run("--print-parameters");
  EXPECT_EQ(p.status, 0);
  EXPECT_NE(p.out.find("set Diffusivity = 2000"), std::string::npos);
  EXPECT_NE(p.out.find("allowed:"), std::string::npos);
}

TEST(CommandLine, BadInputExitsWithStatus2AndOneLine) {
  expect_input_error("signal --receiver 600,10,10", "--receiver");
  expect_input_error("signal --source 10,-1,10", "--source");
  expect_input_error("signal --diffusivity 0", "--diffusivity");
  expect_input_error("signal --diffusivity -5", "--diffusivity");
  expect_input_error("signal --frequency 0", "--frequency");
  expect_input_error("signal --quality -1", "--quality");
  expect_input_error("signal --times 1,-2", "--times");
  expect_input_error("signal --source X2 --receiver X2", "--receiver");
  expect_input_error("signal --source-width -1", "--source-width");
  expect_input_error("signal --frobnicate 3", "--frobnicate");
  expect_input_error("signal --diffusivity abc", "--diffusivity");
  expect_input_error("signal --receiver 1,2", "--receiver");
  expect_input_error("signal --normalisation magic --impactor-diameter 0.1", "normalisation");
  expect_input_error("signal --impactor-diameter 0", "--impactor-diameter");
  expect_input_error("teleport", "teleport");
}

TEST(CommandLine, SignalJsonHasTheDocumentedKeys) {
  const Result r = run("signal --source 317.5,294,104.5 --receiver X2 --times 0.1,0.2,1 --impactor-diameter 0.1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.out), 1);
  for (const char* key : {"\"values\"", "\"peak_time\"", "\"peak_value\"", "\"fall_off_time\"", "\"integral\"",
                          "\"peak_specific_energy\"", "\"gamma\"", "\"amplitude\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  // Q = inf: the fall-off time is infinite and printed as null
  const Result q = run("signal --quality inf --json");
  ASSERT_EQ(q.status, 0) << q.err;
  EXPECT_TRUE(nlohmann::json::parse(q.out)["fall_off_time"].is_null()) << q.out;
}

TEST(CommandLine, RunWritesACompleteDirectoryOrNothing) {
  const fs::path dir = fs::temp_directory_path() / ("rq_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Result ok = run("signature --no-figures --out " + dir.string());
  ASSERT_EQ(ok.status, 0) << ok.err;
  for (const char* f : {"summary.md", "signature.csv", "signature.h5", "parameters.prm", "signature.gp"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // re-running replaces the earlier run directory
  EXPECT_EQ(run("signature --no-figures --out " + dir.string()).status, 0);
  // a bad parameter file leaves nothing behind
  const fs::path bad = fs::temp_directory_path() / ("rq_bad_" + std::to_string(::getpid()) + ".prm");
  { std::ofstream(bad) << "subsection Seismic properties\n  set Diffusivity = -3\nend\n"; }
  const fs::path dir2 = dir.string() + "_bad";
  const Result r = run("signature --parameters " + bad.string() + " --out " + dir2.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir2));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find(dir2.filename().string() + ".tmp"), std::string::npos);
  // an existing directory that is not a run is never overwritten
  const fs::path foreign = dir.string() + "_foreign";
  fs::create_directories(foreign);
  EXPECT_EQ(run("signature --no-figures --out " + foreign.string()).status, 2);
  fs::remove_all(dir);
  fs::remove_all(foreign);
  fs::remove(bad);
}

// The run's Gamma at the receiver follows the one gravity choice (subsection Gravity): under
// Model = local at X2 it uses |g_eff| = 7.7175e-5 m/s^2 of the Itokawa ellipsoid there (the
// gravity stage's closed form, docs/gravity.md, 5 digits), so Gamma is 8.5e-5/7.7175e-5 = 1.1014
// times the constant-gravity run's (Gamma = a/g, a unchanged); 1e-4 relative, the reference's
// digits.  Include spin = false gives |g| = 8.0218e-5.  Both written back into parameters.prm.
TEST(CommandLine, SignatureGammaUsesTheGravityChoiceAtTheReceiver) {
  auto gamma_of = [](const fs::path& dir) {
    std::ifstream in(dir / "summary.md");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("Gamma = ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + 8));
  };
  const fs::path base = fs::temp_directory_path() / ("rq_grav_" + std::to_string(::getpid()));
  const fs::path prm = base.string() + ".prm";
  ASSERT_EQ(run("signature --no-figures --out " + base.string() + "_c").status, 0);
  { std::ofstream(prm) << "subsection Gravity\n  set Model = local\nend\n"; }
  const Result l = run("signature --no-figures --parameters " + prm.string() + " --out " + base.string() + "_l");
  ASSERT_EQ(l.status, 0) << l.err;
  { std::ofstream(prm) << "subsection Gravity\n  set Model = local\n  set Include spin = false\nend\n"; }
  ASSERT_EQ(run("signature --no-figures --parameters " + prm.string() + " --out " + base.string() + "_n").status, 0);
  const double gc = gamma_of(base.string() + "_c"), gl = gamma_of(base.string() + "_l"), gn = gamma_of(base.string() + "_n");
  ASSERT_GT(gc, 0.0);
  EXPECT_NEAR(gl / gc, 8.5e-5 / 7.7175e-5, 1e-4 * 8.5e-5 / 7.7175e-5);
  EXPECT_NEAR(gn / gc, 8.5e-5 / 8.0218e-5, 1e-4 * 8.5e-5 / 8.0218e-5);
  std::ifstream back(base.string() + "_n/parameters.prm");
  const std::string written((std::istreambuf_iterator<char>(back)), std::istreambuf_iterator<char>());
  EXPECT_NE(written.find("set Include spin = false"), std::string::npos);
  EXPECT_NE(written.find("set Model = local"), std::string::npos);
  // an x,y,z receiver off the ellipsoid under local is refused, naming the receiver
  { std::ofstream(prm) << "subsection Gravity\n  set Model = local\nend\nsubsection Signal\n  set Receiver = 100,100,100\nend\n"; }
  const Result bad = run("signature --no-figures --parameters " + prm.string() + " --out " + base.string() + "_b");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("Signal/Receiver"), std::string::npos) << bad.err;
  for (const char* s : {"_c", "_l", "_n", "_b"}) fs::remove_all(base.string() + s);
  fs::remove(prm);
}

// The seismic frequency is a pipeline parameter: with Frequency choice = lamb-equal-volume the
// run uses Lamb's breathing mode of the equal-volume sphere, f = 0.407983 v_p / R_eq with
// R_eq = (535*294*209/8)^(1/3) = 160.17 m (Lamb's nu = 1/4 root, test_modal_lamb), and records
// the value it used in parameters.prm.
TEST(CommandLine, FrequencyChoiceLambFeedsTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("rq_freq_" + std::to_string(::getpid()));
  const fs::path prm = dir.string() + ".prm";
  { std::ofstream(prm) << "subsection Seismic properties\n  set Frequency choice = lamb-equal-volume\nend\n"; }
  const Result r = run("signature --no-figures --parameters " + prm.string() + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "parameters.prm");
  std::string line, f;
  while (std::getline(in, line))
    if (line.find("set Seismic frequency") != std::string::npos) f = line.substr(line.find('=') + 1);
  const double r_eq = std::cbrt(535.0 * 294.0 * 209.0 / 8.0);
  EXPECT_NEAR(std::stod(f), 0.407983 * 8.0 / r_eq, 1e-6);
  fs::remove_all(dir);
  fs::remove(prm);
}

// Integer options are integers: a fraction, inf or an out-of-range count is exit 2 naming the
// option, never truncated (2.9 -> 2) or cast (inf -> undefined).  The checks come before the
// mesh is read, so no mesh is needed.
TEST(CommandLine, IntegerOptionsAreNotTruncated) {
  const std::string fem = "signal --model fem --mesh missing.msh --source 0,0,0 --receiver 1,0,0 --source-width 1 ";
  expect_input_error(fem + "--fem-degree 2.9", "--fem-degree");
  expect_input_error(fem + "--fem-degree inf", "--fem-degree");
  expect_input_error(fem + "--fem-degree 3", "--fem-degree");
  expect_input_error(fem + "--samples-per-decade 1e30", "--samples-per-decade");
  expect_input_error(fem + "--samples-per-decade 12.5", "--samples-per-decade");
  expect_input_error("modes --method lamb --radius 100 --vp 8 --poisson 0.25 --count 2.5", "--count");
  expect_input_error("modes --method lamb --radius 100 --vp 8 --poisson 0.25 --count inf", "--count");
  expect_input_error("modes --method fem --shape sphere --radius 100 --vp 8 --poisson 0.25 --refinements 1.5", "--refinements");
  expect_input_error("modes --method fem --shape sphere --radius 100 --vp 8 --poisson 0.25 --degree nan", "--degree");
}

// One axis convention on the command line: --curved-axes takes FULL lengths (as every --axes),
// --curved-ellipsoid the older SEMI-axes; both at once is ambiguous and refused, as is a
// non-positive length.  Checked before the mesh is read.
TEST(CommandLine, CurvedAxesAreFullLengthsAndExcludeTheSemiAxisForm) {
  const std::string fem = "signal --model fem --mesh missing.msh --source 0,0,0 --receiver 1,0,0 --source-width 1 ";
  expect_input_error(fem + "--curved-axes 535,294,209 --curved-ellipsoid 267.5,147,104.5", "--curved-axes");
  expect_input_error(fem + "--curved-axes 535,0,209", "--curved-axes");
  const Result h = run("signal --model fem --help");
  EXPECT_NE(h.out.find("FULL lengths"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("SEMI-axes"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("deprecated"), std::string::npos) << h.out;
  // The deprecated semi-axis form still works: one warning line on stderr, then the run goes on
  // (here to the error of the missing mesh).  A non-positive semi-axis is refused first, by name.
  const Result d = run(fem + "--curved-ellipsoid 267.5,147,104.5");
  EXPECT_EQ(d.status, 2);
  EXPECT_EQ(lines(d.err), 2) << d.err;
  EXPECT_EQ(d.err.rfind("rubblequake: warning: --curved-ellipsoid takes semi-axes and is deprecated; use "
                        "--curved-axes with full lengths\nrubblequake: error: ",
                        0),
            0u)
      << d.err;
  expect_input_error(fem + "--curved-ellipsoid 267.5,0,104.5", "--curved-ellipsoid");
}

// VTU snapshot times given past the end time are an error, not silently dropped.
TEST(CommandLine, VtuTimesPastTheEndTimeAreAnError) {
  expect_input_error("signal --model fem --mesh missing.msh --source 0,0,0 --receiver 1,0,0 --source-width 1 "
                     "--end-time 10 --vtu snap --vtu-times 1,100",
                     "--vtu-times");
}

// `rubblequake --help` lists every subcommand's full name, then at least two spaces, then its
// summary (a long name such as transfer-table ran into its summary before).
TEST(CommandLine, HelpSeparatesEveryNameFromItsSummary) {
  const Result h = run("--help");
  ASSERT_EQ(h.status, 0);
  const auto start = h.out.find("subcommands:\n");
  ASSERT_NE(start, std::string::npos);
  std::size_t pos = start + 13;
  int n = 0;
  while (pos < h.out.size() && h.out.compare(pos, 2, "  ") == 0) {
    const std::string line = h.out.substr(pos, h.out.find('\n', pos) - pos);
    const auto name_end = line.find(' ', 2);
    ASSERT_NE(name_end, std::string::npos) << line;
    EXPECT_EQ(line.compare(name_end, 2, "  "), 0) << line;
    pos += line.size() + 1;
    ++n;
  }
  EXPECT_GE(n, 5);
  EXPECT_NE(h.out.find("  transfer-table  "), std::string::npos) << h.out;
}

// Inputs refused where they enter (each of these used to pass and fail later, or fail with exit
// 1): a length, density, speed or time outside its physical range is one line naming the entry
// and the range, exit 2, and nothing written.
namespace {
std::string prm_file(const std::string& name, const std::string& text) {
  const fs::path p = rq_test::temp_path("ranges_" + name + ".prm");
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(InputRanges, BodyAxesBeyondAnyBodyAreRefusedWhenTheFileIsRead) {
  // 1e300 m axes used to run two stages and fail with "schedule: event 0: amplitude = nan".
  const std::string prm = prm_file("axes", "subsection Body\n  set Axes = 1e300, 294, 209\nend\n");
  const fs::path out = fs::path(rq_test::temp_path("ranges_out"));
  fs::remove_all(out);
  expect_input_error("run --preset ci --parameters " + prm + " --out " + out.string() + " --no-bed-cache", "Axes");
  const Result r = run("run --preset ci --parameters " + prm + " --out " + out.string());
  EXPECT_NE(r.err.find("1e+06"), std::string::npos) << r.err;  // the range's upper bound, 1000 km
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  // The same through history and a bulk density of 1e-3 kg/m^3.
  expect_input_error("history --parameters " + prm, "Axes");
  expect_input_error("history --parameters " + prm_file("rho", "subsection Body\n  set Bulk density = 1e-3\nend\n"),
                     "Bulk density");
  fs::remove(prm);
}

TEST(InputRanges, LifetimeBeyondTheAgeOfTheSolarSystemIsRefusedNamingLifetime) {
  // Used to exit 1 with "the see schedule has no event" (a Poisson draw of ~1e288 gave 0).
  expect_input_error("history --lifetime 1e300", "lifetime");
  const Result r = run("history --lifetime 1e300");
  EXPECT_NE(r.err.find("4.6e+09"), std::string::npos) << r.err;
  expect_input_error("history --parameters " + prm_file("life", "subsection History\n  set Lifetime = 1e12\nend\n"),
                     "Lifetime");
}

TEST(InputRanges, ExpectedCountsTooLargeToHoldAreAnInputErrorNotAnEmptyHistory) {
  // Every entry within its range, but together 1e4 x the intrinsic probability over a 100 km body
  // for 4 Gyr: ~1e13 impacts in bin 1, far beyond memory.
  const std::string prm = prm_file("counts",
                                   "subsection History\n  set Lifetime = 4e9\n  set Collision radius = 1e5\n"
                                   "  set Intrinsic collision probability = 2e-14\nend\n");
  expect_input_error("history --parameters " + prm, "expected impacts");
  fs::remove(prm);
}

TEST(InputRanges, MeshSizesThatCannotFitInMemoryAreRefusedWithTheEstimate) {
  // 0.05 m on the 535 x 294 x 209 m ellipsoid: ~8e11 tetrahedra. The old guard (>= 1e-4 of the
  // thinnest extent, 0.0209 m) let it through to Gmsh.
  const fs::path msh = fs::path(rq_test::temp_path("ranges.msh"));
  expect_input_error("mesh --shape ellipsoid --axes 535,294,209 --size 0.05 --out " + msh.string(), "--size");
  const Result r = run("mesh --shape ellipsoid --axes 535,294,209 --size 0.05 --out " + msh.string());
  EXPECT_NE(r.err.find("tetrahedra"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("GiB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(msh));
  EXPECT_FALSE(fs::exists(msh.string() + ".partial.msh"));
}

TEST(InputRanges, BuiltInEllipsoidMeshSizeIsCheckedBeforeTheSourceWidth) {
  // With the default Source/Width = 0, fem-table:ellipsoid:0.001 used to be reported as a
  // source-width problem; the mesh size is the first thing wrong.
  const std::string prm = prm_file("femtable", "subsection History\n  set Loading = fem-table:ellipsoid:0.001\nend\n");
  const fs::path out = fs::path(rq_test::temp_path("ranges_fem"));
  expect_input_error("run --preset ci --parameters " + prm + " --out " + out.string(), "History/Loading");
  const Result r = run("run --preset ci --parameters " + prm + " --out " + out.string());
  EXPECT_EQ(r.err.find("Source/Width"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(prm);
}

TEST(InputRanges, CommandLineOptionsHaveTheSameRanges) {
  // Each used to run on (exit 0 with an overflowed signal) or fail later with exit 1.
  expect_input_error("signal --diffusivity 1e300", "diffusivity");
  expect_input_error("signal --source-width 1e300", "source-width");
  expect_input_error("signal --impactor-diameter 1e300", "--impactor-diameter");
  expect_input_error("gravity --axes 1e300,294,209 --point X2", "--axes");
  expect_input_error("gravity --density 1e9 --point X2", "--density");
  expect_input_error("history --d-max 1e300", "--d-max");
}

TEST(InputRanges, MeshAndModeLengthsHaveTheirRangesToo) {
  expect_input_error("mesh --shape ellipsoid --axes 1e300,2,2 --size 1 --out " + rq_test::temp_path("big.msh"), "--axes");
  expect_input_error("modes --radius 1e300", "--radius");
  expect_input_error("modes --radius 100 --poisson 0.25 --vp 1e300", "vp");
}
