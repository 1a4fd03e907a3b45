#pragma once
// Physical units for case-file values.
//
// A quantity is written as a number followed by an optional unit expression:
//   "1.2 MPa", "0.2mm", "30 deg", "3.5 mPa*s", "450 ml/s", "1 g/cm^3", "2.5e-3".
// Every value is converted to the coherent SI unit its key declares; a bare number is
// taken to be in that SI unit already.
//
// Unit expressions: symbols joined by '*' and '/', each symbol optionally raised to an
// integer power with '^' (left to right, so "J/kg/K" = J/(kg*K)); "1" stands for no unit
// ("1/s"), and parentheses group.
//   base symbols:     m  kg  s  rad  K
//   derived symbols:  N  Pa  J  W  Hz  L (or l)  g  deg  min  h
//   SI prefixes:      G M k c m u (or µ) n   -- on every symbol except kg, deg, min, h
// Angles are a dimension of their own (rad), so "30 deg" cannot be given for a length.
#include <array>
#include <string>

namespace valvesim::config {

/// Exponents of the base dimensions: length (m), mass (kg), time (s), angle (rad),
/// temperature (K).
struct Dimension {
  std::array<int, 5> exponents{};

  bool operator==(const Dimension&) const = default;
  bool dimensionless() const { return *this == Dimension{}; }
  Dimension operator*(const Dimension& other) const;
  Dimension operator/(const Dimension& other) const;
  Dimension pow(int power) const;
};

/// A parsed unit expression: value_in_si = number * numerator / denominator. Prefixes
/// and units below one (m, u, g, L) go to the denominator as exact powers of ten, so
/// "12.5 us" converts to the double nearest 1.25e-5.
struct UnitScale {
  double numerator = 1.0;
  double denominator = 1.0;
  Dimension dimension;

  double to_si() const { return numerator / denominator; }
  double apply(double value) const { return value * numerator / denominator; }
};

/// Parses a unit expression such as "mPa*s" or "g/cm^3"; "" and "1" are dimensionless.
/// Throws valvesim::Error (problem + fix, no location) for an unknown symbol or bad syntax.
UnitScale parse_unit(const std::string& expression);

/// Converts `text` ("1.2 MPa", "2.5e-3") to the SI value for `si_unit`, the coherent SI
/// unit the key is declared in ("Pa", "m^3/s", "kg/m^3"; "" or "1" for dimensionless).
/// Throws valvesim::Error when the text is not a finite number with a unit of the
/// declared dimension, e.g. "expects a quantity in Pa (pressure); '0.2 mm' is a length".
/// Throws std::logic_error when `si_unit` itself is not a coherent SI unit (a bug).
double parse_quantity(const std::string& text, const std::string& si_unit);

/// "pressure", "length", "dynamic viscosity", ... for a unit expression; for dimensions
/// without a common name, the SI form ("kg*m^-4*s^-1").
std::string dimension_name(const std::string& si_unit);
std::string dimension_name(const Dimension& dimension);

/// The dimension in SI base symbols, e.g. "kg*m^-1*s^-2"; "1" when dimensionless.
std::string si_expression(const Dimension& dimension);

/// True when `expression` is a coherent SI unit (conversion factor 1), which is what a
/// schema must declare. Throws like parse_unit() when it does not parse.
bool is_coherent_si(const std::string& expression);

}  // namespace valvesim::config
