#pragma once
// valvesim::config::Schema — every parameter of a case file, declared once.
//
// Each key is declared with its type, a default (or `required` / `optional`), a valid
// range or set of values, an SI unit and a help text, in the spirit of deal.II's
// ParameterHandler. Input YAML is validated against the schema (see parse.hpp): unknown
// keys, wrong types, out-of-range values and missing required keys are errors that name
// the file, line, field and the fix. The same declarations produce the documentation
// (describe()) and the resolved configuration written beside the results.
//
//   Schema fung, svk, material, solid;
//   fung.real("c", 10e3, "Pa", "Fung stiffness", Range::positive());
//   svk.real("E", required, "Pa", "Young's modulus", Range::positive())
//       .real("nu", 0.45, "", "Poisson's ratio", Range{-1.0, 0.5, false, false});
//   material.one_of("type", "constitutive law", {{"fung", fung}, {"svk", svk}});
//   solid.real("thickness", 0.5e-3, "m", "leaflet thickness", Range::positive())
//       .section("material", material, "leaflet material");
//
// Declaration mistakes (a key declared twice, a default outside its own range, a unit
// that is not coherent SI) are programming errors and throw std::logic_error.
#include <climits>
#include <concepts>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace valvesim::config {

class Schema;

/// Tag: the key must be given in the input.
struct Required {
  explicit constexpr Required() = default;
};
/// Tag: the key may be left out; Node::has() tells whether it was given.
struct Optional {
  explicit constexpr Optional() = default;
};
inline constexpr Required required{};
inline constexpr Optional optional{};

enum class Presence { defaulted, is_required, is_optional };

namespace detail {
template <class T>
struct is_vector : std::false_type {};
template <class E>
struct is_vector<std::vector<E>> : std::true_type {};
struct NotAVector {};
template <class T>
struct element {
  using type = NotAVector;
};
template <class E>
struct element<std::vector<E>> {
  using type = E;
};

// Which C++ values may serve as the default of a key of type T (no bool -> number,
// no 3.5 -> integer).
template <class T, class U>
concept default_value_for = (std::same_as<T, double> &&
                             std::is_arithmetic_v<std::remove_cvref_t<U>> &&
                             !std::same_as<std::remove_cvref_t<U>, bool>) ||
                            (std::same_as<T, long> && std::integral<std::remove_cvref_t<U>> &&
                             !std::same_as<std::remove_cvref_t<U>, bool>) ||
                            (std::same_as<T, bool> && std::same_as<std::remove_cvref_t<U>, bool>) ||
                            (std::same_as<T, std::string> && std::convertible_to<U, std::string>) ||
                            (is_vector<T>::value && std::same_as<std::remove_cvref_t<U>, T>);
}  // namespace detail

/// The default of a key: a value, `required` or `optional`. Converts implicitly, so
/// builder calls read `real("nu", 0.45, ...)`, `real("E", required, ...)`,
/// `real_vector("axis", {0, 0, 1}, ...)`.
template <class T>
class Default {
 public:
  // Implicit on purpose: these make the builder calls read naturally. (clang-format 14
  // mangles requires-clauses, hence the off/on.)
  // clang-format off
  Default(Required) : presence_(Presence::is_required) {}  // NOLINT(google-explicit-constructor)
  Default(Optional) : presence_(Presence::is_optional) {}  // NOLINT(google-explicit-constructor)

  template <class U>
    requires detail::default_value_for<T, U>
  Default(U&& value)  // NOLINT(google-explicit-constructor)
      : presence_(Presence::defaulted), value_(static_cast<T>(std::forward<U>(value))) {}

  Default(std::initializer_list<typename detail::element<T>::type> values)  // NOLINT
    requires detail::is_vector<T>::value
      : presence_(Presence::defaulted), value_(values) {}
  // clang-format on

  Presence presence() const { return presence_; }
  const T& value() const { return value_; }

 private:
  Presence presence_;
  T value_{};
};

/// Valid interval of a real (or of each element of a real vector). Unbounded by default.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range greater_than(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, true};
  }
  static Range closed(double lo, double hi) { return {lo, hi, true, true}; }
  static Range open(double lo, double hi) { return {lo, hi, false, false}; }

  bool bounded() const;
  bool contains(double value) const;
  /// "(0, 0.5]", "> 0", ">= 1e-3", "any value" — the unit, if given, is appended.
  std::string describe(const std::string& unit = {}) const;
};

/// Valid inclusive interval of an integer. Unbounded by default.
struct IntegerRange {
  long min = LONG_MIN;
  long max = LONG_MAX;

  bool bounded() const { return min != LONG_MIN || max != LONG_MAX; }
  bool contains(long value) const { return value >= min && value <= max; }
  /// "[1, 100]", ">= 1", "<= 10", "any value".
  std::string describe() const;
};

enum class Kind { real, integer, boolean, string, real_vector, string_list, section, list };

/// "real", "integer", ... for messages.
const char* kind_name(Kind kind);

/// A stored value: real / real_vector in SI units.
using Value = std::variant<std::monostate, double, long, bool, std::string, std::vector<double>,
                           std::vector<std::string>>;

/// One declared key. Read-only view for tools (describe(), the resolver).
struct Field {
  std::string key;
  Kind kind = Kind::real;
  std::string help;
  Presence presence = Presence::defaulted;
  Value default_value;                   ///< set when presence == defaulted (not sections)
  std::string unit;                      ///< real, real_vector: SI unit, "" = dimensionless
  Range range;                           ///< real, real_vector (per element)
  IntegerRange integer_range;            ///< integer
  std::vector<std::string> allowed;      ///< string: allowed values, empty = free text
  int length = -1;                       ///< real_vector: required length, -1 = any
  std::shared_ptr<const Schema> schema;  ///< section: its keys; list: each item's keys
};

/// A polymorphic part of a map: the string key `discriminator.key` selects which
/// alternative's keys are allowed in the same map.
struct OneOf {
  Field discriminator;  ///< a required string whose allowed values are the alternatives
  std::vector<std::pair<std::string, std::shared_ptr<const Schema>>> alternatives;  ///< sorted
  std::size_t position = 0;  ///< number of common keys declared before one_of()

  const Schema* find(const std::string& name) const;
  std::vector<std::string> names() const;
};

class Schema {
 public:
  Schema() = default;

  // ---- builder: each returns *this so declarations chain ----------------------------
  /// A real in SI unit `unit` ("Pa", "m^3/s", "" for dimensionless); the input may use
  /// any unit of the same dimension ("1.2 MPa"). NaN and infinity are rejected.
  Schema& real(const std::string& key, Default<double> value, const std::string& unit,
               const std::string& help, Range range = {});
  /// An integer written without decimal point or exponent.
  Schema& integer(const std::string& key, Default<long> value, const std::string& help,
                  IntegerRange range = {});
  Schema& boolean(const std::string& key, Default<bool> value, const std::string& help);
  /// Text; with `allowed` non-empty the value must be one of them (case-sensitive).
  Schema& string(const std::string& key, Default<std::string> value, const std::string& help,
                 std::vector<std::string> allowed = {});
  /// A YAML list of reals, each with a unit of `unit`'s dimension; `length` -1 = any.
  Schema& real_vector(const std::string& key, Default<std::vector<double>> value, int length,
                      const std::string& unit, const std::string& help, Range range = {});
  Schema& string_list(const std::string& key, Default<std::vector<std::string>> value,
                      const std::string& help);
  /// A nested map. Absent = all its defaults (then its own required keys are reported).
  Schema& section(const std::string& key, Schema sub, const std::string& help);
  /// A nested map that must be given.
  Schema& section(const std::string& key, Schema sub, const std::string& help, Required);
  /// A nested map that may be left out entirely (Node::has() tells).
  Schema& section(const std::string& key, Schema sub, const std::string& help, Optional);
  /// A YAML list of maps, each validated against `item`. Absent or empty = no items.
  Schema& list(const std::string& key, Schema item, const std::string& help);
  /// A list of maps with at least one item.
  Schema& list(const std::string& key, Schema item, const std::string& help, Required);
  /// Polymorphic map: the value of `discriminator` (a required string that must name one
  /// of `alternatives`) selects which further keys the map allows, with their defaults.
  /// At most one per schema; alternatives may not themselves contain one_of().
  Schema& one_of(const std::string& discriminator, const std::string& help,
                 std::map<std::string, Schema> alternatives);

  // ---- queries --------------------------------------------------------------------
  /// Common keys in declaration order (without the discriminator or alternatives).
  const std::vector<Field>& fields() const { return fields_; }
  /// The polymorphic part, or nullptr.
  const OneOf* alternatives() const { return one_of_ ? &*one_of_ : nullptr; }
  /// A common key or the discriminator; nullptr if neither.
  const Field* find(const std::string& key) const;
  /// The keys valid in a map of this schema whose discriminator selects `alternative`
  /// ("" = none selected), in declaration order: common keys, the discriminator where
  /// one_of() was declared, then the alternative's keys.
  std::vector<const Field*> ordered_fields(const std::string& alternative = {}) const;
  /// True if `key` is declared here or in any alternative.
  bool declares(const std::string& key) const;

 private:
  void add(Field field);
  void check_new_key(const std::string& key) const;

  std::vector<Field> fields_;
  std::optional<OneOf> one_of_;
};

}  // namespace valvesim::config
