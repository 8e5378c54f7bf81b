# Thin command-line tools: parse arguments, call the libraries, turn
# exceptions into file:line:col messages and documented exit codes.
if(NOT RIME_ENGINE_ONLY)
  find_package(CLI11 REQUIRED)
  file(GLOB RIME_CLI_SOURCES CONFIGURE_DEPENDS rime/*.cpp)
endif()
if(NOT RIME_ENGINE_ONLY AND RIME_CLI_SOURCES)
  add_executable(rime ${RIME_CLI_SOURCES})
  target_link_libraries(rime PRIVATE rime_scene rime_render CLI11::CLI11)
  # rime granular (cmd_granular.cpp)
  target_link_libraries(rime PRIVATE rime_granular)
  if(TARGET rime_io)
    target_link_libraries(rime PRIVATE rime_io)
  endif()
  if(TARGET rime_granular_bench)
    target_link_libraries(rime PRIVATE rime_granular_bench)
  endif()
  if(TARGET rime_engine_bench)
    target_link_libraries(rime PRIVATE rime_engine_bench)
    target_compile_definitions(rime PRIVATE RIME_WITH_BENCH=1)
  endif()
  set_target_properties(rime PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

# The engine benchmarks alone, for the GPU machine (see tools/gpu-check.sh).
if(TARGET rime_engine_bench)
  add_executable(rime-engine-bench bench/engine_bench_main.cpp)
  # benchmark::benchmark comes through rime_engine_bench: the imported target
  # from engine/'s find_package is not visible in this directory.
  target_link_libraries(rime-engine-bench PRIVATE rime_engine_bench)
  set_target_properties(rime-engine-bench PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin BUILD_RPATH "\$ORIGIN")
endif()
