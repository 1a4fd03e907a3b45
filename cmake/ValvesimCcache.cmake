# Use ccache when it is installed. CI clones into a fresh folder each run, so
# CCACHE_BASEDIR (set by .ci/run and the quick-start script) makes paths relative
# and lets the cache hit across clones.
find_program(VALVESIM_CCACHE ccache)
if(VALVESIM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${VALVESIM_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VALVESIM_CCACHE})
  message(STATUS "valvesim: compiling through ccache (${VALVESIM_CCACHE})")
endif()
