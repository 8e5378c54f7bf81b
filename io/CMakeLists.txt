# rime_io: caches and images. OpenVDB is confined to the vdb_*.cpp
# translation units here, OpenEXR to exr_image.cpp; public headers expose only rime types.
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(ZLIB REQUIRED)
file(GLOB RIME_IO_SOURCES CONFIGURE_DEPENDS *.cpp)
if(NOT RIME_IO_SOURCES)
  return()
endif()
add_library(rime_io STATIC ${RIME_IO_SOURCES})
target_include_directories(rime_io PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rime_io PUBLIC rime_engine PRIVATE OpenVDB::openvdb TBB::tbb OpenEXR::OpenEXR ZLIB::ZLIB)
