// The HDF5 writer: datasets and attributes read back with the HDF5 C API as written.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"

namespace {
std::string read_string_attribute(hid_t file, const char* object, const char* name) {
  const hid_t a = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  H5Aread(a, t, s.data());
  H5Tclose(t);
  H5Aclose(a);
  return std::string(s.c_str());
}
}  // namespace

TEST(Hdf5File, DatasetsAndAttributesReadBack) {
  const auto path = (std::filesystem::temp_directory_path() / ("rq_h5_" + std::to_string(::getpid()) + ".h5")).string();
  const std::vector<double> data{0.5, 1.5, 2.5e-300, 3e300};
  {
    rubblequake::Hdf5File f(path);
    f.dataset("/series/eps", data, "1", "normalised energy");
    f.group("/parameters/Seismic properties");
    f.attribute("/parameters/Seismic properties", "Diffusivity", 2000.0);
    f.attribute("/", "model", "cuboid");
    f.close();
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t d = H5Dopen2(file, "/series/eps", H5P_DEFAULT);
  std::vector<double> back(data.size());
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
  H5Dclose(d);
  EXPECT_EQ(back, data);  // bit-exact
  EXPECT_EQ(read_string_attribute(file, "/series/eps", "units"), "1");
  EXPECT_EQ(read_string_attribute(file, "/", "model"), "cuboid");
  double k = 0;
  const hid_t a = H5Aopen_by_name(file, "/parameters/Seismic properties", "Diffusivity", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_DOUBLE, &k);
  H5Aclose(a);
  EXPECT_EQ(k, 2000.0);
  H5Fclose(file);
  std::filesystem::remove(path);
}

TEST(Hdf5File, UnwritablePathIsARunError) {
  EXPECT_THROW(rubblequake::Hdf5File("/nonexistent-dir/x.h5"), rubblequake::RunError);
}
