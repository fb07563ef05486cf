# export: sessions in the formats other tools read (HDF5). A library of its own
# so that core stays free of HDF5; the app and the window link it.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(ringalign_export STATIC session_hdf5.cpp)
target_include_directories(ringalign_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ringalign_export PUBLIC ringalign_core PRIVATE HDF5::HDF5)
