# rubblequake::output — run directories, atomic files, CSV tables and gnuplot figures, shared by
# app/ and validation/ (HDF5 through rq_hdf5io); zcom_compare.h overlays the z-COM series of
# several bin runs (fig:difficA) and reads finished shake directories (nlohmann/json.hpp, header
# only from the system include directory: no link item, so the exported package needs nothing more).
rq_add_library(output
  SOURCES src/output.cpp src/zcom_compare.cpp src/progress.cpp
  PUBLIC_DEPS rq_core rq_hdf5io)
rq_add_test(test_output_zcom_compare SOURCES ${PROJECT_SOURCE_DIR}/tests/test_output_zcom_compare.cpp LIBS rq_output)
