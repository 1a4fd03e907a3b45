#include "common/core/error.hpp"

#include <sstream>

namespace valvesim {

std::string format_error(const std::string& problem, const ErrorContext& where,
                         const std::string& fix) {
  std::ostringstream out;
  if (!where.file.empty()) {
    out << where.file;
    if (where.line > 0) out << ':' << where.line;
    out << ": ";
  }
  if (!where.field.empty()) {
    out << "field '" << where.field << "'";
    if (!where.value.empty()) out << " = " << where.value;
    out << ": ";
  } else if (!where.value.empty()) {
    out << "value '" << where.value << "': ";
  }
  out << problem;
  if (problem.empty() || problem.back() != '.') out << '.';
  if (!fix.empty()) {
    out << " Fix: " << fix;
    if (fix.back() != '.') out << '.';
  }
  return out.str();
}

Error::Error(const std::string& problem, const ErrorContext& where, const std::string& fix)
    : std::runtime_error(format_error(problem, where, fix)),
      problem_(problem),
      fix_(fix),
      where_(where) {}

}  // namespace valvesim
