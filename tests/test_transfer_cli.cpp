// `rubblequake transfer-table` end to end: the saved table, loaded back, gives the signal at the
// patch for an impact at a surface site; by reciprocity it matches a direct FEM solve with the
// source at that site (`signal --model fem`) and it ends on the damped plateau exp(-lambda T).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "support.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"

using namespace rubblequake::diffusion::fem;

namespace {
double json_number(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + p + key.size() + 3, nullptr);
}
}  // namespace

TEST(TransferTableCli, TableMatchesDirectSolveBySymmetry) {
  const std::string base = (std::filesystem::temp_directory_path() / ("rq_ttcli_" + std::to_string(::getpid()))).string();
  const std::string mesh = base + ".msh", table_file = base + ".h5";
  ASSERT_EQ(rq_test::run_rubblequake("mesh --shape ellipsoid --axes 100,60,40 --size 6.5 --out " + mesh).status, 0);
  const std::string common = " --mesh " + mesh + " --source-width 8 --diffusivity 500 --end-time 200 --quality 50";
  const auto r = rq_test::run_rubblequake("transfer-table --patch 0,30,0 --out " + table_file + common);
  ASSERT_EQ(r.status, 0) << r.err;
  const TransferTable t = load_transfer_table(table_file);
  ASSERT_GT(t.sites.size(), 100u);
  // an impact site on the surface 30.6 m (3.8 sigma) from the patch: (30, 30 sqrt(1 - (30/50)^2), 0)
  const rubblequake::Vec3 site{30.0, 24.0, 0.0};
  const auto d = rq_test::run_rubblequake("signal --model fem --source " + std::to_string(site[0]) + "," +
                                          std::to_string(site[1]) + ",0 --receiver 0,30,0 --json" + common);
  ASSERT_EQ(d.status, 0) << d.err;
  const auto m = t.metrics(site);
  // Reciprocity holds exactly for the continuous problem; the two discrete solves differ by the
  // source's discretisation at two different places and the table's linear interpolation between
  // surface vertices (h = 6.5 m, sigma = 8 m): 3 % on the peak, 5 % on its time.
  EXPECT_NEAR(m.peak_value, json_number(d.out, "peak_value"), 0.03 * m.peak_value);
  EXPECT_NEAR(m.peak_time, json_number(d.out, "peak_time"), 0.05 * m.peak_time);
  // By T = 200 s the small body (L^2/K = 20 s) has equilibrated: eps = exp(-lambda T) everywhere.
  const double lam = 2.0 * M_PI * 0.0197 / 50.0;
  EXPECT_NEAR(t.epsilon(site, 200.0), std::exp(-lam * 200.0), 1e-3 * std::exp(-lam * 200.0));
  std::filesystem::remove(mesh);
  std::filesystem::remove(table_file);
}

// `signal --model fem` gives the same shaking keys as the closed form and writes VTU snapshots.
// On a cuboid mesh (P2, h = 4 m, sigma = 2 m, receiver 6 m = 3 sigma away) the FEM peak is within
// 1 % of eq. 2.4 (FemVsClosedForm), so Gamma ~ sqrt(eps_p) agrees within 1 %.
TEST(SignalFemCli, ShakingKeysAndVtuSnapshots) {
  const std::string base = (std::filesystem::temp_directory_path() / ("rq_fem_vtu_" + std::to_string(::getpid()))).string();
  ASSERT_EQ(rq_test::run_rubblequake("mesh --shape cuboid --dims 40,30,20 --size 4 --out " + base + ".msh").status, 0);
  const std::string common = " --source 20,30,10 --receiver 20,30,4 --source-width 2 --diffusivity 50 --impactor-diameter 0.1 --json";
  const auto f = rq_test::run_rubblequake("signal --model fem --mesh " + base + ".msh --end-time 200 --vtu " + base +
                                          " --vtu-times 0.01,1,100" + common);
  ASSERT_EQ(f.status, 0) << f.err;
  const auto c = rq_test::run_rubblequake("signal --dims 40,30,20" + common);
  ASSERT_EQ(c.status, 0) << c.err;
  for (const char* key : {"gamma", "amplitude", "peak_specific_energy"})
    EXPECT_NEAR(json_number(f.out, key) / json_number(c.out, key), 1.0, 0.01) << key;
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::filesystem::exists(base + "_" + std::to_string(k) + ".vtu")) << k;
  EXPECT_TRUE(std::filesystem::exists(base + ".pvd"));
  const auto bad = rq_test::run_rubblequake("signal --model fem --mesh " + base + ".msh --vtu " + base + " --vtu-times 5,1" + common);
  EXPECT_EQ(bad.status, 2) << bad.err;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    if (e.path().string().rfind(base, 0) == 0) std::filesystem::remove(e.path());
}
