# gw_fields: the shared field format (in-memory FieldSet, HDF5 file + XDMF sidecar).
add_library(gw_fields src/field_set.cpp src/field_file.cpp src/hdf5.cpp src/h5md.cpp src/units.cpp src/xdmf.cpp)
gw_module(gw_fields)
# gw/fields/hdf5.hpp is the one HDF5 layer of the workbench: HDF5 is a public dependency.
target_link_libraries(gw_fields PUBLIC gw_common gw_hdf5 PRIVATE gw_warnings)
