// Transfer tables survive a round trip through HDF5 bit for bit, and damaged files are
// rejected with an InputError naming the transfer table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"

using namespace rubblequake;
using namespace rubblequake::diffusion::fem;

namespace {
std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rq_tt_" + std::to_string(::getpid()) + "_" + name)).string();
}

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
  const std::string f = temp("ok.h5");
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

TEST(TransferTableIo, MissingOrCorruptFilesAreInputErrors) {
  auto parameter_of = [](const std::string& file) {
    try {
      load_transfer_table(file);
    } catch (const InputError& e) {
      return e.parameter();
    }
    return std::string("none");
  };
  EXPECT_EQ(parameter_of(temp("does-not-exist.h5")), "transfer table");
  const std::string junk = temp("junk.h5");
  std::ofstream(junk) << "this is not an HDF5 file\n";
  EXPECT_EQ(parameter_of(junk), "transfer table");
  // an HDF5 file whose values do not match its sites
  const std::string bad = temp("bad.h5");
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
