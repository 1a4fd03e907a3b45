#pragma once
// Internal to valvesim_io: ErrorContext builders for errors about one file.
#include <filesystem>
#include <string>

#include "common/core/error.hpp"

namespace valvesim::io::detail {

inline ErrorContext file_context(const std::filesystem::path& file, const std::string& field = {},
                                 const std::string& value = {}, int line = 0) {
  ErrorContext where;
  where.file = file.string();
  where.line = line;
  where.field = field;
  where.value = value;
  return where;
}

}  // namespace valvesim::io::detail
