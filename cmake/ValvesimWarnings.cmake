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
