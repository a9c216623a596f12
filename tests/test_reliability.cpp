// Reliability: the same parameters and seed give the same HDF5 content whatever the thread
// count.  `rubblequake history` samples an ensemble of histories on --threads worker threads;
// the schedule it writes (HDF5, every dataset and attribute) and its JSON summary must be
// bit-identical for 1 and 2 threads, and must differ for another seed (so that the comparison
// can fail).  The files are compared object by object through the HDF5 library, not byte by
// byte (HDF5 may store object times).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "support.h"

namespace fs = std::filesystem;
using rq_test::run_rubblequake;

namespace {

using Content = std::map<std::string, std::string>;  // "path" or "path@attribute" -> raw bytes + type

std::string raw_type(hid_t type) {
  // class and size identify the stored type well enough for our writers (doubles, fixed strings)
  return std::to_string(static_cast<int>(H5Tget_class(type))) + ":" + std::to_string(H5Tget_size(type)) + ":";
}

herr_t add_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  auto* c = static_cast<std::pair<Content*, std::string>*>(data);
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a), s = H5Aget_space(a);
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::string bytes(static_cast<std::size_t>(n) * H5Tget_size(t), '\0');
  if (!bytes.empty()) H5Aread(a, t, bytes.data());
  (*c->first)[c->second + "@" + name] = raw_type(t) + bytes;
  H5Sclose(s);
  H5Tclose(t);
  H5Aclose(a);
  return 0;
}

void add_object(hid_t file, const std::string& path, Content& c) {
  const hid_t o = H5Oopen(file, path.c_str(), H5P_DEFAULT);
  ASSERT_GE(o, 0) << path;
  if (H5Iget_type(o) == H5I_DATASET) {
    const hid_t t = H5Dget_type(o), s = H5Dget_space(o);
    const int rank = H5Sget_simple_extent_ndims(s);
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(s, dims.data(), nullptr);
    std::string shape;
    for (hsize_t d : dims) shape += std::to_string(d) + "x";
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    std::string bytes(static_cast<std::size_t>(n) * H5Tget_size(t), '\0');
    if (!bytes.empty()) H5Dread(o, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    c[path] = raw_type(t) + shape + ":" + bytes;
    H5Sclose(s);
    H5Tclose(t);
  } else {
    c[path] = "group";
  }
  std::pair<Content*, std::string> data{&c, path};
  hsize_t idx = 0;
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_INC, &idx, add_attribute, &data);
  H5Oclose(o);
}

#if H5_VERSION_GE(1, 12, 0)
herr_t collect(hid_t, const char* name, const H5L_info2_t*, void* data) {
#else
herr_t collect(hid_t, const char* name, const H5L_info_t*, void* data) {
#endif
  static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
  return 0;
}

/// Every object of the file (datasets with type, shape and values; groups) and every attribute.
Content read_content(const std::string& file) {
  Content c;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return c;
  std::vector<std::string> paths{"/"};
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, collect, &paths);
  for (const auto& p : paths) add_object(f, p, c);
  H5Fclose(f);
  return c;
}

std::vector<std::string> differences(const Content& a, const Content& b) {
  std::vector<std::string> d;
  for (const auto& [k, v] : a)
    if (!b.count(k) || b.at(k) != v) d.push_back(k);
  for (const auto& [k, v] : b)
    if (!a.count(k)) d.push_back(k);
  return d;
}

const fs::path& dir() {
  static fs::path d;
  if (d.empty()) {
    d = fs::temp_directory_path() / ("rq_reliability_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
  }
  return d;
}

// D_min = 0.05 m keeps each history small (about 4,000 impacts: a few seconds for 4 of them).
const std::string kHistory = "history --d-min 0.05 --d-cut 0.1 --d-max 1.43 --histories 4 --schedule see ";

}  // namespace

TEST(Reliability, HistoryHdf5AndJsonIdenticalOnOneAndTwoThreads) {
  const std::string a = (dir() / "t1.h5").string(), b = (dir() / "t2.h5").string(), c = (dir() / "s8.h5").string();
  const auto ra = run_rubblequake(kHistory + "--seed 7 --threads 1 --json --out " + a);
  const auto rb = run_rubblequake(kHistory + "--seed 7 --threads 2 --json --out " + b);
  const auto rc = run_rubblequake(kHistory + "--seed 8 --threads 2 --json --out " + c);
  ASSERT_EQ(ra.status, 0) << ra.err;
  ASSERT_EQ(rb.status, 0) << rb.err;
  ASSERT_EQ(rc.status, 0) << rc.err;
  const Content ca = read_content(a), cb = read_content(b), cc = read_content(c);
  ASSERT_GT(ca.size(), 3u);  // the schedule's datasets and attributes were found
  const auto d = differences(ca, cb);
  EXPECT_TRUE(d.empty()) << "first differing object: " << (d.empty() ? "" : d.front());
  EXPECT_EQ(ra.out, rb.out);  // the JSON summary (ensemble statistics included)
  // The CSV written beside the HDF5 file holds the same events, byte for byte.
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(slurp(dir() / "t1.csv"), slurp(dir() / "t2.csv"));
  // Another seed changes the content (the comparison above is not blind).
  EXPECT_FALSE(differences(ca, cc).empty());
  EXPECT_NE(ra.out, rc.out);
}
