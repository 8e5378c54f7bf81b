# rime_render: the path tracer. Embree 3 is included by embree_scene.cpp only and TBB by
# renderer.cpp only (CI has two cores: keep those heavy headers out of every other TU);
# public headers expose rime types. OpenEXR comes through rime_io.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
file(GLOB RIME_RENDER_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(rime_render STATIC ${RIME_RENDER_SOURCES})
target_include_directories(rime_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rime_render PUBLIC rime_engine rime_io rime_scene PRIVATE embree TBB::tbb)
