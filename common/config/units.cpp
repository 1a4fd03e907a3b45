#include "common/config/units.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include "common/config/detail/text.hpp"
#include "common/core/error.hpp"

namespace valvesim::config {

Dimension Dimension::operator*(const Dimension& other) const {
  Dimension out;
  for (std::size_t i = 0; i < exponents.size(); ++i) {
    out.exponents[i] = exponents[i] + other.exponents[i];
  }
  return out;
}

Dimension Dimension::operator/(const Dimension& other) const { return *this * other.pow(-1); }

Dimension Dimension::pow(int power) const {
  Dimension out;
  for (std::size_t i = 0; i < exponents.size(); ++i) out.exponents[i] = exponents[i] * power;
  return out;
}

namespace {

// Order of Dimension::exponents.
enum Base { kLength, kMass, kTime, kAngle, kTemperature };

constexpr Dimension dim(int m, int kg, int s, int rad = 0, int kelvin = 0) {
  return Dimension{{m, kg, s, rad, kelvin}};
}

struct Symbol {
  std::string_view name;
  double numerator;
  double denominator;
  Dimension dimension;
  bool takes_prefix;
};

const std::vector<Symbol>& symbols() {
  static const std::vector<Symbol> table = {
      {"m", 1.0, 1.0, dim(1, 0, 0), true},
      {"kg", 1.0, 1.0, dim(0, 1, 0), false},
      {"g", 1.0, 1e3, dim(0, 1, 0), true},
      {"s", 1.0, 1.0, dim(0, 0, 1), true},
      {"min", 60.0, 1.0, dim(0, 0, 1), false},
      {"h", 3600.0, 1.0, dim(0, 0, 1), false},
      {"rad", 1.0, 1.0, dim(0, 0, 0, 1), true},
      {"deg", std::numbers::pi, 180.0, dim(0, 0, 0, 1), false},
      {"K", 1.0, 1.0, dim(0, 0, 0, 0, 1), true},
      {"N", 1.0, 1.0, dim(1, 1, -2), true},
      {"Pa", 1.0, 1.0, dim(-1, 1, -2), true},
      // Millimetre of mercury, the clinic's pressure unit: 13.5951 g/cm^3 x 9.80665 m/s^2 x
      // 1 mm = 133.322387415 Pa (the conventional value; SI Brochure, 8th ed., table 9).
      {"mmHg", 133.322387415, 1.0, dim(-1, 1, -2), false},
      {"J", 1.0, 1.0, dim(2, 1, -2), true},
      {"W", 1.0, 1.0, dim(2, 1, -3), true},
      {"Hz", 1.0, 1.0, dim(0, 0, -1), true},
      {"L", 1.0, 1e3, dim(3, 0, 0), true},
      {"l", 1.0, 1e3, dim(3, 0, 0), true},
  };
  return table;
}

struct Prefix {
  std::string_view name;
  double numerator;
  double denominator;
};

constexpr Prefix kPrefixes[] = {
    {"G", 1e9, 1.0},
    {"M", 1e6, 1.0},
    {"k", 1e3, 1.0},
    {"c", 1.0, 1e2},
    {"m", 1.0, 1e3},
    {"u", 1.0, 1e6},
    {"\u00b5", 1.0, 1e6} /* micro sign */,
    {"\u03bc", 1.0, 1e6} /* Greek mu */,
    {"n", 1.0, 1e9},
};

std::optional<UnitScale> lookup_symbol(std::string_view word) {
  for (const auto& symbol : symbols()) {
    if (word == symbol.name) {
      return UnitScale{symbol.numerator, symbol.denominator, symbol.dimension};
    }
  }
  for (const auto& prefix : kPrefixes) {
    if (word.size() <= prefix.name.size() || !word.starts_with(prefix.name)) continue;
    const std::string_view rest = word.substr(prefix.name.size());
    for (const auto& symbol : symbols()) {
      if (symbol.takes_prefix && rest == symbol.name) {
        return UnitScale{prefix.numerator * symbol.numerator,
                         prefix.denominator * symbol.denominator, symbol.dimension};
      }
    }
  }
  return std::nullopt;
}

std::vector<std::string> all_symbol_spellings() {
  std::vector<std::string> out;
  for (const auto& symbol : symbols()) out.emplace_back(symbol.name);
  for (const auto& prefix : kPrefixes) {
    if (prefix.name.size() != 1) continue;  // ASCII spellings suffice for suggestions
    for (const auto& symbol : symbols()) {
      if (symbol.takes_prefix) out.push_back(std::string(prefix.name) + std::string(symbol.name));
    }
  }
  return out;
}

const char* const kUnitHelp =
    "Units are SI symbols (m kg s rad K N Pa J W Hz L g deg min h, and mmHg) with prefixes G M k c "
    "m u n, "
    "combined with '*', '/' and '^', e.g. 'mPa*s', 'g/cm^3', 'ml/s'";

// Recursive-descent parser for unit expressions.
class UnitParser {
 public:
  explicit UnitParser(std::string_view text) : text_(text) {}

  UnitScale parse() {
    skip_space();
    if (at_end()) return {};
    UnitScale result = expression();
    skip_space();
    if (!at_end()) {
      if (is_symbol_char(text_[pos_])) {
        fail("units must be joined with '*' or '/', not a space",
             "write e.g. 'Pa*s' instead of 'Pa s'");
      }
      fail("unexpected '" + std::string(text_.substr(pos_)) + "'", kUnitHelp);
    }
    return result;
  }

 private:
  UnitScale expression() {
    UnitScale result = factor();
    for (;;) {
      skip_space();
      if (at_end() || (text_[pos_] != '*' && text_[pos_] != '/')) return result;
      const bool divide = text_[pos_] == '/';
      ++pos_;
      const UnitScale rhs = factor();
      if (divide) {
        result.numerator *= rhs.denominator;
        result.denominator *= rhs.numerator;
        result.dimension = result.dimension / rhs.dimension;
      } else {
        result.numerator *= rhs.numerator;
        result.denominator *= rhs.denominator;
        result.dimension = result.dimension * rhs.dimension;
      }
    }
  }

  UnitScale factor() {
    UnitScale base = primary();
    skip_space();
    if (at_end() || text_[pos_] != '^') return base;
    ++pos_;
    skip_space();
    const std::size_t start = pos_;
    if (!at_end() && (text_[pos_] == '-' || text_[pos_] == '+')) ++pos_;
    while (!at_end() && std::isdigit(static_cast<unsigned char>(text_[pos_])) != 0) ++pos_;
    int power = 0;
    const std::string_view digits = text_.substr(start, pos_ - start);
    const std::string_view unsigned_digits =
        !digits.empty() && digits[0] == '+' ? digits.substr(1) : digits;
    const auto [end, ec] = std::from_chars(unsigned_digits.data(),
                                           unsigned_digits.data() + unsigned_digits.size(), power);
    if (ec != std::errc{} || end != unsigned_digits.data() + unsigned_digits.size()) {
      fail("'^' must be followed by an integer power", "write e.g. 'cm^3' or 's^-1'");
    }
    const double numerator = std::pow(base.numerator, std::abs(power));
    const double denominator = std::pow(base.denominator, std::abs(power));
    base.numerator = power >= 0 ? numerator : denominator;
    base.denominator = power >= 0 ? denominator : numerator;
    base.dimension = base.dimension.pow(power);
    return base;
  }

  UnitScale primary() {
    skip_space();
    if (at_end()) fail("a unit is missing after '*', '/' or '('", kUnitHelp);
    if (text_[pos_] == '(') {
      ++pos_;
      UnitScale inner = expression();
      skip_space();
      if (at_end() || text_[pos_] != ')') fail("a ')' is missing", "close every '(' with ')'");
      ++pos_;
      return inner;
    }
    if (text_[pos_] == '1') {
      ++pos_;
      return {};
    }
    const std::size_t start = pos_;
    while (!at_end() && is_symbol_char(text_[pos_])) ++pos_;
    const std::string_view word = text_.substr(start, pos_ - start);
    if (word.empty()) fail("unexpected '" + std::string(text_.substr(pos_)) + "'", kUnitHelp);
    if (auto scale = lookup_symbol(word)) return *scale;
    fail("unknown unit '" + std::string(word) + "'",
         detail::did_you_mean(detail::nearest(std::string(word), all_symbol_spellings())) +
             kUnitHelp);
  }

  static bool is_symbol_char(char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isalpha(u) != 0 || u >= 0x80;  // bytes of UTF-8 'µ'
  }

  bool at_end() const { return pos_ >= text_.size(); }
  void skip_space() {
    while (!at_end() && std::isspace(static_cast<unsigned char>(text_[pos_])) != 0) ++pos_;
  }
  [[noreturn]] void fail(const std::string& problem, const std::string& fix) const {
    throw Error("in unit '" + std::string(text_) + "': " + problem, {}, fix);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

struct NamedDimension {
  Dimension dimension;
  const char* name;
  const char* example;  // a quantity in a common non-SI unit, for fixes
};

const std::vector<NamedDimension>& named_dimensions() {
  static const std::vector<NamedDimension> table = {
      {dim(0, 0, 0), "dimensionless", "0.3"},
      {dim(1, 0, 0), "length", "0.5 mm"},
      {dim(2, 0, 0), "area", "2 cm^2"},
      {dim(3, 0, 0), "volume", "70 ml"},
      {dim(-1, 0, 0), "inverse length", "0.1 1/mm"},
      {dim(0, 1, 0), "mass", "5 g"},
      {dim(0, 0, 1), "time", "0.8 s"},
      {dim(0, 0, 0, 1), "angle", "30 deg"},
      {dim(0, 0, 0, 0, 1), "temperature", "310 K"},
      {dim(0, 0, -1), "frequency", "1.2 Hz"},
      {dim(0, 0, -1, 1), "angular velocity", "2 rad/s"},
      {dim(1, 0, -1), "velocity", "1.5 m/s"},
      {dim(1, 0, -2), "acceleration", "9.81 m/s^2"},
      {dim(1, 1, -2), "force", "2 N"},
      {dim(0, 1, -2), "force per length", "0.5 N/mm"},
      {dim(-1, 1, -2), "pressure", "120 kPa"},
      {dim(-2, 1, -2), "pressure gradient", "1 kPa/m"},
      {dim(2, 1, -2), "energy", "1 mJ"},
      {dim(2, 1, -3), "power", "1 W"},
      {dim(-3, 1, 0), "density", "1.06 g/cm^3"},
      {dim(-2, 1, 0), "areal density", "0.1 kg/m^2"},
      {dim(-1, 1, -1), "dynamic viscosity", "3.5 mPa*s"},
      {dim(2, 0, -1), "kinematic viscosity", "3.3 mm^2/s"},
      {dim(3, 0, -1), "volumetric flow rate", "450 ml/s"},
      {dim(0, 1, -1), "mass flow rate", "0.5 kg/s"},
      {dim(-4, 1, -1), "hydraulic resistance", "1e7 Pa*s/m^3"},
      {dim(-4, 1, 0), "hydraulic inertance", "1e5 Pa*s^2/m^3"},
      {dim(4, -1, 2), "hydraulic compliance", "1 ml/kPa"},
  };
  return table;
}

const NamedDimension* find_named(const Dimension& d) {
  for (const auto& entry : named_dimensions()) {
    if (entry.dimension == d) return &entry;
  }
  return nullptr;
}

UnitScale parse_declared_unit(const std::string& si_unit) {
  UnitScale scale;
  try {
    scale = parse_unit(si_unit);
  } catch (const Error& e) {
    throw std::logic_error("config: declared unit '" + si_unit + "' does not parse: " + e.what());
  }
  if (std::abs(scale.to_si() - 1.0) > 1e-14) {
    throw std::logic_error("config: declared unit '" + si_unit +
                           "' is not a coherent SI unit; declare keys in SI units");
  }
  return scale;
}

// "Pa (pressure)", "m^3/s (volumetric flow rate)".
std::string unit_with_name(const std::string& si_unit, const Dimension& d) {
  return si_unit + " (" + dimension_name(d) + ")";
}

// "is a length", "is dimensionless", "has the dimension kg*m^-4".
std::string describe_given(const Dimension& d) {
  if (d.dimensionless()) return "is dimensionless";
  if (find_named(d) != nullptr) return "is " + detail::with_article(dimension_name(d));
  return "has the dimension " + si_expression(d);
}

}  // namespace

UnitScale parse_unit(const std::string& expression) {
  const std::string_view trimmed = detail::trim(expression);
  if (trimmed == "1") return {};
  return UnitParser(trimmed).parse();
}

bool is_coherent_si(const std::string& expression) {
  return std::abs(parse_unit(expression).to_si() - 1.0) <= 1e-14;
}

double parse_quantity(const std::string& text, const std::string& si_unit) {
  const UnitScale declared = parse_declared_unit(si_unit);
  const bool plain = declared.dimension.dimensionless();
  const std::string expected =
      plain ? "a plain number" : "a quantity in " + unit_with_name(si_unit, declared.dimension);
  const NamedDimension* named = find_named(declared.dimension);
  const std::string example = named != nullptr ? named->example : "1";
  const std::string how = plain ? "write a plain number such as 0.3"
                                : "write a number in " + si_unit + ", or a number with a unit of " +
                                      dimension_name(declared.dimension) + " such as '" + example +
                                      "'";

  const std::string_view body = detail::trim(text);
  if (body.empty()) throw Error("expects " + expected + " but the value is empty", {}, how);
  if (detail::names_non_finite(body)) {
    throw Error("expects " + expected + "; '" + std::string(body) + "' is not a finite number", {},
                how);
  }
  const std::size_t length = detail::scan_number(body);
  if (length == 0) {
    throw Error("expects " + expected + "; '" + std::string(body) + "' is not a number", {}, how);
  }
  std::string_view number = body.substr(0, length);
  if (number[0] == '+') number.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (ec == std::errc::result_out_of_range) {
    throw Error("expects " + expected + "; '" + std::string(body) + "' is too large for a double",
                {}, how);
  }
  if (ec != std::errc{} || end != number.data() + number.size()) {
    throw Error("expects " + expected + "; '" + std::string(body) + "' is not a number", {}, how);
  }

  const std::string unit_text(detail::trim(body.substr(length)));
  if (unit_text.empty()) return value;
  if (plain) {
    throw Error("expects a plain number without a unit; '" + std::string(body) +
                    "' states the unit '" + unit_text + "'",
                {}, "remove the unit '" + unit_text + "'");
  }
  UnitScale given;
  try {
    given = parse_unit(unit_text);
  } catch (const Error& e) {
    throw Error("expects " + expected + "; " + e.problem(), {}, e.fix());
  }
  if (given.dimension != declared.dimension) {
    throw Error(
        "expects " + expected + "; '" + std::string(body) + "' " + describe_given(given.dimension),
        {}, how);
  }
  const double si = given.apply(value);
  if (!std::isfinite(si)) {
    throw Error("expects " + expected + "; '" + std::string(body) + "' overflows in SI units", {},
                how);
  }
  return si;
}

std::string dimension_name(const Dimension& dimension) {
  if (const NamedDimension* named = find_named(dimension)) return named->name;
  return si_expression(dimension);
}

std::string dimension_name(const std::string& si_unit) {
  return dimension_name(parse_unit(si_unit).dimension);
}

std::string si_expression(const Dimension& dimension) {
  static constexpr std::pair<Base, const char*> kOrder[] = {
      {kMass, "kg"}, {kLength, "m"}, {kTime, "s"}, {kAngle, "rad"}, {kTemperature, "K"}};
  std::string out;
  for (const auto& [base, symbol] : kOrder) {
    const int e = dimension.exponents[base];
    if (e == 0) continue;
    if (!out.empty()) out += "*";
    out += symbol;
    if (e != 1) {
      out += '^';
      out += std::to_string(e);
    }
  }
  return out.empty() ? "1" : out;
}

}  // namespace valvesim::config
