#pragma once
// valvesim::Error — the one exception type for problems a user can fix.
//
// Every message names where the problem is (file, and line or field), what was
// wrong (the offending value) and how to fix it, following the preCICE style:
//   "case.yaml:12: field 'solid.material.nu' = 0.7 is out of range [-1, 0.5).
//    Fix: choose a Poisson's ratio below 0.5."
// Internal invariants use assert(); input checks always throw Error, also in
// release builds.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace valvesim {

struct ErrorContext {
  std::string file;   ///< input file the problem was found in (may be empty)
  int line = 0;       ///< 1-based line in that file, 0 when unknown
  std::string field;  ///< dotted key path or column name (may be empty)
  std::string value;  ///< the offending value as the user wrote it (may be empty)
};

/// Context for a problem found in one file (optionally at a field and a 1-based line).
inline ErrorContext file_context(const std::filesystem::path& file, const std::string& field = {},
                                 const std::string& value = {}, int line = 0) {
  ErrorContext where;
  where.file = file.string();
  where.line = line;
  where.field = field;
  where.value = value;
  return where;
}

class Error : public std::runtime_error {
 public:
  /// @param problem what was wrong, as a sentence without trailing period
  /// @param fix     what the user should do (empty if nothing sensible can be said)
  Error(const std::string& problem, const ErrorContext& where = {}, const std::string& fix = {});

  const std::string& problem() const { return problem_; }
  const std::string& fix() const { return fix_; }
  const ErrorContext& where() const { return where_; }

 private:
  std::string problem_;
  std::string fix_;
  ErrorContext where_;
};

/// Formats "file:line: field 'a.b' = v: problem. Fix: ..." (parts present only).
std::string format_error(const std::string& problem, const ErrorContext& where,
                         const std::string& fix);

}  // namespace valvesim
