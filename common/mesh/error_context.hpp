#pragma once
// Small builders of valvesim::ErrorContext for the mesh library (designated
// initialisers that omit members trip -Wmissing-field-initializers on GCC 12).
#include <string>

#include "common/core/error.hpp"

namespace valvesim::mesh {

inline ErrorContext in_file(const std::string& file) {
  ErrorContext where;
  where.file = file;
  return where;
}

inline ErrorContext at_field(const std::string& field, const std::string& value = {}) {
  ErrorContext where;
  where.field = field;
  where.value = value;
  return where;
}

}  // namespace valvesim::mesh
