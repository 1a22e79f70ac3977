# gw_fields: the shared field format (in-memory FieldSet, HDF5 file + XDMF sidecar).
add_library(gw_fields src/field_set.cpp src/field_file.cpp src/hdf5_util.cpp src/xdmf.cpp src/units.cpp)
target_include_directories(gw_fields PUBLIC include)
# The public header needs only gw_common; HDF5 is an implementation detail.
target_link_libraries(gw_fields PUBLIC gw_common PRIVATE gw_hdf5 gw_warnings)
