#include "rubblequake/core/hdf5_file.h"

#include <hdf5.h>

#include "rubblequake/core/errors.h"

namespace rubblequake {

struct Hdf5File::Impl {
  hid_t file = -1;
  std::string path;
};

namespace {
void check(herr_t status, const std::string& what) {
  if (status < 0) throw RunError("HDF5: " + what + " failed");
}
hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) throw RunError("HDF5: " + what + " failed");
  return id;
}
}  // namespace

Hdf5File::Hdf5File(const std::string& path) : impl_(std::make_unique<Impl>()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become RunError, not stderr noise
  impl_->path = path;
  impl_->file = check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "creating " + path);
}

Hdf5File::~Hdf5File() {
  if (impl_ && impl_->file >= 0) H5Fclose(impl_->file);
}

void Hdf5File::close() {
  if (impl_->file >= 0) {
    check(H5Fclose(impl_->file), "closing " + impl_->path);
    impl_->file = -1;
  }
}

void Hdf5File::group(const std::string& path) {
  // An existing group (made as the parent of an earlier one) is kept. H5Lexists is asked about
  // each link from the root down, since HDF5 1.10 fails on a path with a missing parent.
  bool exists = true;
  for (std::size_t at = path.find('/', 1);; at = path.find('/', at + 1)) {
    const std::string prefix = at == std::string::npos ? path : path.substr(0, at);
    if (H5Lexists(impl_->file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      exists = false;
      break;
    }
    if (at == std::string::npos) break;
  }
  if (exists) return;
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t g = H5Gcreate2(impl_->file, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  check(H5Gclose(check_id(g, "creating group " + path)), "closing group " + path);
}

void Hdf5File::attribute(const std::string& object, const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = check_id(H5Acreate_by_name(impl_->file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                             H5P_DEFAULT, H5P_DEFAULT),
                           "attribute " + name);
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(a, type, v.c_str()), "writing attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

void Hdf5File::attribute(const std::string& object, const std::string& name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = check_id(H5Acreate_by_name(impl_->file, object.c_str(), name.c_str(), H5T_NATIVE_DOUBLE, space,
                                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           "attribute " + name);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "writing attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
}

void Hdf5File::attribute(const std::string& object, const std::string& name, const std::vector<double>& values) {
  const hsize_t n = values.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t a = check_id(H5Acreate_by_name(impl_->file, object.c_str(), name.c_str(), H5T_NATIVE_DOUBLE, space,
                                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           "attribute " + name);
  if (n) check(H5Awrite(a, H5T_NATIVE_DOUBLE, values.data()), "writing attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
}

void Hdf5File::scalar(const std::string& path, double value, const std::string& units, const std::string& description) {
  const hid_t space = H5Screate(H5S_SCALAR);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t d = check_id(H5Dcreate2(impl_->file, path.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT),
                           "creating dataset " + path);
  H5Pclose(lcpl);
  check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value), "writing dataset " + path);
  H5Dclose(d);
  H5Sclose(space);
  attribute(path, "units", units);
  attribute(path, "description", description);
}

void Hdf5File::dataset(const std::string& path, const std::vector<double>& data, const std::string& units,
                       const std::string& description) {
  const hsize_t n = data.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t d = check_id(H5Dcreate2(impl_->file, path.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT),
                           "creating dataset " + path);
  H5Pclose(lcpl);
  check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "writing dataset " + path);
  H5Dclose(d);
  H5Sclose(space);
  attribute(path, "units", units);
  attribute(path, "description", description);
}

void Hdf5File::dataset(const std::string& path, std::size_t rows, std::size_t cols, const std::vector<double>& data,
                       const std::string& units, const std::string& description) {
  if (data.size() != rows * cols) throw RunError("HDF5: dataset " + path + " has the wrong size");
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t d = check_id(H5Dcreate2(impl_->file, path.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT),
                           "creating dataset " + path);
  H5Pclose(lcpl);
  if (!data.empty())
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "writing dataset " + path);
  H5Dclose(d);
  H5Sclose(space);
  attribute(path, "units", units);
  attribute(path, "description", description);
}

struct Hdf5Reader::Impl {
  hid_t file = -1;
  std::string path, parameter;
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(parameter, "'" + path + "': " + what, "an HDF5 file written by rubblequake");
  }
};

Hdf5Reader::Hdf5Reader(const std::string& path, std::string parameter) : impl_(std::make_unique<Impl>()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  impl_->path = path;
  impl_->parameter = std::move(parameter);
  if (H5Fis_hdf5(path.c_str()) <= 0) impl_->fail("missing, unreadable or not an HDF5 file");
  impl_->file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (impl_->file < 0) impl_->fail("cannot be opened");
}

Hdf5Reader::~Hdf5Reader() {
  if (impl_ && impl_->file >= 0) H5Fclose(impl_->file);
}

bool Hdf5Reader::has(const std::string& path) const { return H5Lexists(impl_->file, path.c_str(), H5P_DEFAULT) > 0; }

std::vector<double> Hdf5Reader::dataset(const std::string& path, std::vector<std::size_t>& dims) const {
  if (H5Lexists(impl_->file, path.c_str(), H5P_DEFAULT) <= 0) impl_->fail("has no dataset " + path);
  const hid_t d = H5Dopen2(impl_->file, path.c_str(), H5P_DEFAULT);
  if (d < 0) impl_->fail("cannot open dataset " + path);
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 1 || rank > 2) {
    H5Sclose(space);
    H5Dclose(d);
    impl_->fail("dataset " + path + " is not 1-D or 2-D");
  }
  hsize_t h[2] = {0, 0};
  H5Sget_simple_extent_dims(space, h, nullptr);
  dims.assign(h, h + rank);
  std::size_t n = 1;
  for (auto k : dims) n *= k;
  std::vector<double> out(n);
  const herr_t st = n ? H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) : 0;
  H5Sclose(space);
  H5Dclose(d);
  if (st < 0) impl_->fail("cannot read dataset " + path);
  return out;
}

double Hdf5Reader::scalar(const std::string& path) const {
  if (H5Lexists(impl_->file, path.c_str(), H5P_DEFAULT) <= 0) impl_->fail("has no dataset " + path);
  const hid_t d = H5Dopen2(impl_->file, path.c_str(), H5P_DEFAULT);
  if (d < 0) impl_->fail("cannot open dataset " + path);
  const hid_t space = H5Dget_space(d);
  const bool is_scalar = H5Sget_simple_extent_type(space) == H5S_SCALAR;
  double v = 0.0;
  const herr_t st = is_scalar ? H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) : -1;
  H5Sclose(space);
  H5Dclose(d);
  if (!is_scalar) impl_->fail("dataset " + path + " is not a scalar");
  if (st < 0) impl_->fail("cannot read dataset " + path);
  return v;
}

double Hdf5Reader::attribute_double(const std::string& object, const std::string& name) const {
  const hid_t a = H5Aopen_by_name(impl_->file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) impl_->fail("has no attribute " + object + ":" + name);
  double v = 0.0;
  const herr_t st = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  if (st < 0) impl_->fail("attribute " + name + " is not a number");
  return v;
}

std::string Hdf5Reader::attribute_string(const std::string& object, const std::string& name) const {
  const hid_t a = H5Aopen_by_name(impl_->file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) impl_->fail("has no attribute " + object + ":" + name);
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  const herr_t st = H5Tget_class(t) == H5T_STRING ? H5Aread(a, t, s.data()) : -1;
  H5Tclose(t);
  H5Aclose(a);
  if (st < 0) impl_->fail("attribute " + name + " is not a string");
  return std::string(s.c_str());
}

}  // namespace rubblequake
