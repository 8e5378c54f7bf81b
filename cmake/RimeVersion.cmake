# Records the version and the git revision in a generated header, so every
# output (cache metadata, EXR headers, logs) can say what produced it.
find_package(Git QUIET)
set(RIME_GIT_REVISION "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE RIME_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT RIME_GIT_REVISION)
    set(RIME_GIT_REVISION "unknown")
  endif()
endif()
configure_file(${CMAKE_SOURCE_DIR}/engine/core/version.h.in
               ${CMAKE_BINARY_DIR}/generated/rime/version.h @ONLY)
