#pragma once
// Expression — a formula of position and time given in a case file, e.g. a
// prescribed displacement "1e-3*(x + y/2)" or an amplitude "0.5*(1-cos(pi*t/2))".
// Variables: x, y, z (reference position [m]) and t (time [s], or the load
// factor in static analyses); constants pi and e; the usual functions (sin, cos,
// tan, asin, acos, atan, sinh, cosh, tanh, exp, log, sqrt, abs, min, max, ...).
// Parsing and evaluation are done by muparser; this class keeps it out of headers.
#include <memory>
#include <string>

#include "common/core/error.hpp"

namespace valvesim {

class Expression {
 public:
  /// Parses text; a syntax error or an unknown variable throws Error at `where`.
  Expression(const std::string& text, const ErrorContext& where);
  ~Expression();
  Expression(const Expression& other);
  Expression& operator=(const Expression& other);

  double operator()(double x, double y, double z, double t) const;
  const std::string& text() const { return text_; }
  /// True if the formula uses x, y or z.
  bool depends_on_position() const { return uses_position_; }

 private:
  struct Impl;
  std::string text_;
  ErrorContext where_;
  bool uses_position_ = false;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valvesim
