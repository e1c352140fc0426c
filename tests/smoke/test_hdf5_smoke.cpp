// ctest-labels: smoke
// Serial HDF5 is installed and works: write a dataset with an attribute, read both back.
#include <doctest/doctest.h>

#include <hdf5.h>

#include <cstdio>
#include <string>
#include <vector>

TEST_CASE("HDF5 writes and reads back a dataset with a unit attribute") {
#ifdef H5_HAVE_PARALLEL
  FAIL("linked against the parallel HDF5 flavour; the serial one is required");
#endif
  const std::string path = "hdf5_smoke.h5";
  const std::vector<double> data{1.0, 2.5, -3.0, 4e10};
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(f >= 0);
  hsize_t dims[1] = {data.size()};
  hid_t space = H5Screate_simple(1, dims, nullptr);
  hid_t ds =
      H5Dcreate2(f, "values", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0);
  hid_t str = H5Tcopy(H5T_C_S1);
  H5Tset_size(str, 2);
  hid_t aspace = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(ds, "unit", str, aspace, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Awrite(attr, str, "Pa") >= 0);
  H5Aclose(attr);
  H5Sclose(aspace);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);

  f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  ds = H5Dopen2(f, "values", H5P_DEFAULT);
  std::vector<double> back(data.size());
  REQUIRE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data()) >= 0);
  CHECK(back == data);
  attr = H5Aopen(ds, "unit", H5P_DEFAULT);
  char unit[3] = {0, 0, 0};
  H5Aread(attr, str, unit);
  CHECK(std::string(unit, 2) == "Pa");
  H5Aclose(attr);
  H5Tclose(str);
  H5Dclose(ds);
  H5Fclose(f);
  std::remove(path.c_str());
}
