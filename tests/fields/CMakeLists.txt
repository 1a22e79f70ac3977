# h5ls (hdf5-tools, installed by scripts/install-deps.sh) gives a second, tool-based view of the
# layout besides the C-API check; a missing h5ls makes that test fail rather than skip.
find_program(GW_H5LS_EXECUTABLE h5ls)
gw_add_gtest(test_fields LABEL unit
  SOURCES test_field_set.cpp test_field_file.cpp
  LIBS gw_fields gw_hdf5)
target_compile_definitions(test_fields PRIVATE GW_H5LS="${GW_H5LS_EXECUTABLE}")
gw_add_gtest(test_fields_h5md LABEL unit SOURCES test_h5md.cpp LIBS gw_fields)
