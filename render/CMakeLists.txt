# rime_render: the path tracer (Embree 3, TBB). It grows with the Renderer
# issue; for now it holds the film accumulator shared by renders and tests.
file(GLOB RIME_RENDER_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(rime_render STATIC ${RIME_RENDER_SOURCES})
target_include_directories(rime_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rime_render PUBLIC rime_engine)
