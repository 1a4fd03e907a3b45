# valvesim_config: declarative schema for case files, YAML validation with errors that
# name file, line, field and fix, units, and the describe/resolved writers.
add_library(valvesim_config
  units.cpp
  schema.cpp
  node.cpp
  parse.cpp
  describe.cpp
  detail/text.cpp
  detail/yaml_writer.cpp)
valvesim_target_defaults(valvesim_config)
target_link_libraries(valvesim_config PUBLIC valvesim_core PRIVATE yaml-cpp)
