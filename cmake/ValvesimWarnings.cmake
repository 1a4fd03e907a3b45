# Compiler warnings for project targets: call valvesim_target_defaults(<target>).
add_library(valvesim_warnings INTERFACE)
target_compile_options(valvesim_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough
  -Wno-missing-field-initializers>)
if(VALVESIM_WERROR)
  target_compile_options(valvesim_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
if(VALVESIM_SANITIZE)
  # Eigen turns its "malloc is already 16-byte aligned" shortcut off under AddressSanitizer
  # (Memory.h: `!defined(__SANITIZE_ADDRESS__)`) and then offsets its blocks itself
  # (handmade_aligned_malloc). libgmsh, built without the sanitizer, frees Eigen blocks with
  # plain free(): when one of its Eigen calls resolves to this program's instantiation, it
  # frees a pointer 16 bytes inside the block ("attempting free on address which was not
  # malloc()-ed" in fullMatrix::luSolve during Frontal-Delaunay meshing). AddressSanitizer's
  # malloc is 16-byte aligned on x86-64, so the shortcut holds and both sides agree.
  target_compile_definitions(valvesim_warnings INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  target_compile_options(valvesim_warnings INTERFACE -fsanitize=address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(valvesim_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(VALVESIM_FUZZ)
  # coverage feedback for libFuzzer in every valvesim library (the targets link -fsanitize=fuzzer)
  target_compile_options(valvesim_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

function(valvesim_target_defaults target)
  target_link_libraries(${target} PRIVATE valvesim_warnings)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
endfunction()
