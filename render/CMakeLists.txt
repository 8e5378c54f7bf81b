# rime_render: the path tracer. Embree 3 is included by embree_scene.cpp only, TBB by
# renderer.cpp only and assimp by mesh_loader.cpp only (CI has two cores: keep those heavy
# headers out of every other TU); public headers expose rime types. OpenEXR comes through
# rime_io.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
file(GLOB RIME_RENDER_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(rime_render STATIC ${RIME_RENDER_SOURCES})
target_include_directories(rime_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rime_render PUBLIC rime_engine rime_io rime_scene
                      PRIVATE embree TBB::tbb assimp::assimp)

# `rime bench render` (render/bench/render_bench.cpp). tools/ defines the rime executable
# after this directory, so the link is deferred to the end of the top-level directory.
if(RIME_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_library(rime_render_bench OBJECT bench/render_bench.cpp)
  target_link_libraries(rime_render_bench PUBLIC rime_render benchmark::benchmark)
  # The fixed benchmark scenes are the repository's scene files.
  target_compile_definitions(rime_render_bench PRIVATE RIME_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  function(rime_link_render_bench)
    if(TARGET rime)
      target_link_libraries(rime PRIVATE rime_render_bench)
    endif()
  endfunction()
  cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL rime_link_render_bench)
endif()
