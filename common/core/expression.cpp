#include "common/core/expression.hpp"

#include <muParser.h>

#include <cmath>

namespace valvesim {

struct Expression::Impl {
  mu::Parser parser;
  mutable double x = 0, y = 0, z = 0, t = 0;
  void bind(const std::string& text) {
    parser.DefineVar("x", &x);
    parser.DefineVar("y", &y);
    parser.DefineVar("z", &z);
    parser.DefineVar("t", &t);
    parser.DefineConst("pi", 3.141592653589793238462643383279502884);
    parser.DefineConst("e", 2.718281828459045235360287471352662498);
    parser.SetExpr(text);
  }
};

Expression::Expression(const std::string& text, const ErrorContext& where)
    : text_(text), where_(where), impl_(std::make_unique<Impl>()) {
  try {
    impl_->bind(text);
    const auto used = impl_->parser.GetUsedVar();  // parses and checks the formula
    uses_position_ = used.count("x") || used.count("y") || used.count("z");
    (void)impl_->parser.Eval();
  } catch (const mu::Parser::exception_type& e) {
    ErrorContext w = where;
    if (w.value.empty()) w.value = "'" + text + "'";
    throw Error("cannot read the formula: " + e.GetMsg(), w,
                "write a formula of x, y, z and t with + - * / ^, numbers, pi and functions "
                "such as sin, cos, exp, sqrt, e.g. '1e-3*(x + y/2)'");
  }
}

Expression::~Expression() = default;

Expression::Expression(const Expression& other) : Expression(other.text_, other.where_) {}

Expression& Expression::operator=(const Expression& other) {
  if (this != &other) {
    Expression copy(other);
    std::swap(text_, copy.text_);
    std::swap(where_, copy.where_);
    std::swap(uses_position_, copy.uses_position_);
    std::swap(impl_, copy.impl_);
  }
  return *this;
}

double Expression::operator()(double x, double y, double z, double t) const {
  impl_->x = x;
  impl_->y = y;
  impl_->z = z;
  impl_->t = t;
  const double v = impl_->parser.Eval();
  if (!std::isfinite(v)) {
    ErrorContext w = where_;
    w.value = "'" + text_ + "'";
    throw Error("the formula gives a non-finite value at x = " + std::to_string(x) + ", y = " +
                    std::to_string(y) + ", z = " + std::to_string(z) + ", t = " + std::to_string(t),
                w, "check for divisions by zero or logarithms of non-positive numbers");
  }
  return v;
}

}  // namespace valvesim
