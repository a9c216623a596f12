// Transfer tables survive a round trip through HDF5 bit for bit, and damaged files are
// rejected with an InputError naming the transfer table.
#include <gtest/gtest.h>

#include "support.h"

#include <filesystem>
#include <fstream>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"

using namespace rubblequake;
using namespace rubblequake::diffusion::fem;

namespace {

// A small table: a square of two triangles, three samples with a plateau-like decay.
TransferTable small_table() {
  TransferTable t;
  t.patch = {0.0, 147.0, 0.0};
  t.source_width = 10.0;
  t.diffusivity = 2000.0;
  t.damping_rate = 8.25e-5;
  t.stats.n_dofs = 1234;
  t.sites = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  t.triangles = {{0, 1, 2}, {0, 2, 3}};
  t.times = {0.0, 1.0, 2.0};
  for (int i = 0; i < 4; ++i) {
    t.values.push_back({0.0, 1.0 + 0.1 * i, 0.9 + 0.1 * i});
    t.rates.push_back({0.0, -0.1, -0.05 * (i + 1)});
  }
  return t;
}
}  // namespace

TEST(TransferTableIo, RoundTripIsExact) {
  const TransferTable t = small_table();
  const std::string f = rq_test::temp_path("ok.h5");
  save_transfer_table(t, f);
  const TransferTable u = load_transfer_table(f);
  EXPECT_EQ(u.patch, t.patch);
  EXPECT_EQ(u.sites, t.sites);
  EXPECT_EQ(u.triangles, t.triangles);
  EXPECT_EQ(u.times, t.times);
  EXPECT_EQ(u.values, t.values);
  EXPECT_EQ(u.rates, t.rates);
  EXPECT_EQ(u.damping_rate, t.damping_rate);
  EXPECT_EQ(u.stats.n_dofs, t.stats.n_dofs);
  // and the loaded table answers the same questions
  for (double time : {0.5, 1.5})
    EXPECT_EQ(u.epsilon({3.0, 4.0, 0.5}, time), t.epsilon({3.0, 4.0, 0.5}, time));
  EXPECT_FALSE(std::filesystem::exists(f + ".tmp"));
  std::filesystem::remove(f);
}

// A quadratic table keeps its edge midpoints (/edge_sites) through the round trip and answers
// as before; a file whose /edge_sites names a site that does not exist is refused.
TEST(TransferTableIo, QuadraticTableRoundTripKeepsTheEdgeMidpoints) {
  TransferTable t = small_table();
  // Midpoints of the edges 01, 12, 20 (= the diagonal) of triangle 0, and 02, 23, 30 of triangle 1.
  for (const Vec3& m : {Vec3{5, 0, 0}, Vec3{10, 5, 0}, Vec3{5, 5, 0}, Vec3{5, 10, 0}, Vec3{0, 5, 0}}) {
    t.sites.push_back(m);
    t.values.push_back({0.0, 1.2, 1.05});
    t.rates.push_back({0.0, -0.12, -0.07});
  }
  t.edge_sites = {{4, 5, 6}, {6, 7, 8}};
  const std::string f = rq_test::temp_path("quadratic.h5");
  save_transfer_table(t, f);
  const TransferTable u = load_transfer_table(f);
  EXPECT_TRUE(u.quadratic());
  EXPECT_EQ(u.edge_sites, t.edge_sites);
  EXPECT_EQ(u.sites, t.sites);
  for (double time : {0.5, 1.5})
    EXPECT_EQ(u.epsilon({3.0, 4.0, 0.5}, time), t.epsilon({3.0, 4.0, 0.5}, time));
  // A linear table written by the same code has no /edge_sites and loads as linear.
  const std::string g = rq_test::temp_path("linear.h5");
  save_transfer_table(small_table(), g);
  EXPECT_FALSE(load_transfer_table(g).quadratic());
  // Corrupt: an edge midpoint outside the sites.
  const std::string bad = rq_test::temp_path("bad-edges.h5");
  {
    Hdf5File h(bad);
    for (const char* a : {"patch_x", "patch_y", "patch_z", "source_width", "diffusivity", "damping_rate", "n_dofs"})
      h.attribute("/", a, 1.0);
    h.dataset("/sites", 3, 3, std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0}, "m", "");
    h.dataset("/triangles", 1, 3, std::vector<double>{0, 1, 2}, "1", "");
    h.dataset("/edge_sites", 1, 3, std::vector<double>{0, 1, 7}, "1", "");
    h.dataset("/times", std::vector<double>{0.0, 1.0}, "s", "");
    h.dataset("/values", 3, 2, std::vector<double>(6, 0.0), "1", "");
    h.dataset("/rates", 3, 2, std::vector<double>(6, 0.0), "1/s", "");
    h.close();
  }
  try {
    load_transfer_table(bad);
    ADD_FAILURE() << "a bad /edge_sites was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "transfer table");
  }
  for (const std::string& x : {f, g, bad}) std::filesystem::remove(x);
}

TEST(TransferTableIo, MissingOrCorruptFilesAreInputErrors) {
  auto parameter_of = [](const std::string& file) {
    try {
      load_transfer_table(file);
    } catch (const InputError& e) {
      return e.parameter();
    }
    return std::string("none");
  };
  EXPECT_EQ(parameter_of(rq_test::temp_path("does-not-exist.h5")), "transfer table");
  const std::string junk = rq_test::temp_path("junk.h5");
  std::ofstream(junk) << "this is not an HDF5 file\n";
  EXPECT_EQ(parameter_of(junk), "transfer table");
  // an HDF5 file whose values do not match its sites
  const std::string bad = rq_test::temp_path("bad.h5");
  {
    Hdf5File h(bad);
    for (const char* a : {"patch_x", "patch_y", "patch_z", "source_width", "diffusivity", "damping_rate", "n_dofs"})
      h.attribute("/", a, 1.0);
    h.dataset("/sites", 2, 3, std::vector<double>(6, 0.0), "m", "");
    h.dataset("/triangles", 0, 3, {}, "1", "");
    h.dataset("/times", std::vector<double>{0.0, 1.0}, "s", "");
    h.dataset("/values", 3, 2, std::vector<double>(6, 0.0), "1", "");
    h.dataset("/rates", 3, 2, std::vector<double>(6, 0.0), "1/s", "");
    h.close();
  }
  EXPECT_EQ(parameter_of(bad), "transfer table");
  std::filesystem::remove(junk);
  std::filesystem::remove(bad);
}

// The table's numbers are datasets with their units (docs/schedule-format.md's convention); the
// corrupt-file tests above write the earlier layout (root attributes), which still loads.
TEST(TransferTableIo, NumbersAreDatasetsWithUnits) {
  const std::string f = rq_test::temp_path("units.h5");
  const TransferTable t = small_table();
  save_transfer_table(t, f);
  {
    const Hdf5Reader r(f);
    EXPECT_EQ(r.scalar("/diffusivity"), t.diffusivity);
    EXPECT_EQ(r.attribute_string("/diffusivity", "units"), "m^2/s");
    EXPECT_EQ(r.attribute_string("/damping_rate", "units"), "1/s");
    EXPECT_EQ(r.attribute_string("/patch", "units"), "m");
  }
  const TransferTable u = load_transfer_table(f);
  EXPECT_EQ(u.patch, t.patch);
  EXPECT_EQ(u.source_width, t.source_width);
  EXPECT_EQ(u.damping_rate, t.damping_rate);
  std::filesystem::remove(f);
}
