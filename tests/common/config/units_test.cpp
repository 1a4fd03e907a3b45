// Unit expressions and quantity conversion to SI.
#include "common/config/units.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>
#include <string>

#include "case_schema.hpp"
#include "common/core/error.hpp"

namespace valvesim::config {
namespace {

using testing::close;

std::string quantity_error(const std::string& text, const std::string& unit) {
  try {
    parse_quantity(text, unit);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "'" << text << "' in " << unit << " was accepted";
  return {};
}

TEST(Units, ConvertsCommonCaseFileUnitsToSi) {
  EXPECT_TRUE(close(parse_quantity("1.2 MPa", "Pa"), 1.2e6));
  EXPECT_TRUE(close(parse_quantity("0.2mm", "m"), 2e-4));
  EXPECT_TRUE(close(parse_quantity("30 deg", "rad"), std::numbers::pi / 6.0));
  EXPECT_TRUE(close(parse_quantity("450 ml/s", "m^3/s"), 4.5e-4));
  EXPECT_TRUE(close(parse_quantity("3.5 mPa*s", "Pa*s"), 3.5e-3));
  EXPECT_TRUE(close(parse_quantity("1 g/cm^3", "kg/m^3"), 1000.0));
  EXPECT_TRUE(close(parse_quantity("2 L/min", "m^3/s"), 2e-3 / 60.0));
  EXPECT_TRUE(close(parse_quantity("1.5 kN", "N"), 1500.0));
  EXPECT_TRUE(close(parse_quantity("72 Hz", "1/s"), 72.0));
  EXPECT_TRUE(close(parse_quantity("1 h", "s"), 3600.0));
  EXPECT_TRUE(close(parse_quantity("5 um", "m"), 5e-6));
  EXPECT_TRUE(close(parse_quantity("5 \u00b5m", "m"), 5e-6));
  EXPECT_TRUE(close(parse_quantity("2 cm^2", "m^2"), 2e-4));
  EXPECT_TRUE(close(parse_quantity("4 J/(kg*K)", "m^2/(s^2*K)"), 4.0));
  EXPECT_TRUE(close(parse_quantity("1 kPa*s/ml", "kg*m^-4*s^-1"), 1e9));
  EXPECT_TRUE(close(parse_quantity("3 ms^-1", "Hz"), 3000.0));
  // The conventional millimetre of mercury, 13.5951 g/cm^3 x 9.80665 m/s^2 x 1 mm.
  EXPECT_TRUE(close(parse_quantity("40 mmHg", "Pa"), 40 * 13.5951e3 * 9.80665e-3));
}

TEST(Units, PrefixesBelowOneConvertWithoutRoundingDrift) {
  EXPECT_EQ(parse_quantity("12.5 us", "s"), 1.25e-5);
  EXPECT_EQ(parse_quantity("0.2 mm", "m"), 2e-4);
  EXPECT_EQ(parse_quantity("450 ml/s", "m^3/s"), 4.5e-4);
  EXPECT_EQ(parse_quantity("1 g/cm^3", "kg/m^3"), 1000.0);
}

TEST(Units, BareNumbersAreTakenAsSi) {
  EXPECT_EQ(parse_quantity("2.5e-3", "m"), 2.5e-3);
  EXPECT_EQ(parse_quantity("-4", "Pa"), -4.0);
  EXPECT_EQ(parse_quantity("+.5", ""), 0.5);
  EXPECT_EQ(parse_quantity("  7  ", "1"), 7.0);
}

TEST(Units, WrongDimensionNamesExpectedAndGiven) {
  const std::string message = quantity_error("0.2 mm", "Pa");
  EXPECT_NE(message.find("expects a quantity in Pa (pressure); '0.2 mm' is a length"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("Fix: write a number in Pa, or a number with a unit of pressure"),
            std::string::npos)
      << message;
  EXPECT_NE(quantity_error("30 deg", "m").find("'30 deg' is an angle"), std::string::npos);
  EXPECT_NE(quantity_error("1 kg*m^-5", "Pa").find("has the dimension kg*m^-5"), std::string::npos);
}

TEST(Units, UnitOnDimensionlessKeyIsAnError) {
  const std::string message = quantity_error("0.3 mm", "");
  EXPECT_NE(message.find("expects a plain number without a unit"), std::string::npos) << message;
  EXPECT_NE(message.find("remove the unit 'mm'"), std::string::npos) << message;
}

TEST(Units, UnknownUnitSuggestsCaseVariants) {
  const std::string message = quantity_error("1.2 mpa", "Pa");
  EXPECT_NE(message.find("unknown unit 'mpa'"), std::string::npos) << message;
  EXPECT_NE(message.find("'mPa'"), std::string::npos) << message;
  EXPECT_NE(message.find("'MPa'"), std::string::npos) << message;
  EXPECT_NE(quantity_error("1 Pa s", "Pa*s").find("joined with '*'"), std::string::npos);
  EXPECT_NE(quantity_error("1 m^x", "m^2").find("integer power"), std::string::npos);
}

TEST(Units, RejectsNonNumbersAndNonFiniteValues) {
  EXPECT_NE(quantity_error("abc", "m").find("'abc' is not a number"), std::string::npos);
  EXPECT_NE(quantity_error("", "m").find("value is empty"), std::string::npos);
  for (const char* text : {"nan", ".nan", "inf", "-.inf", "Infinity"}) {
    EXPECT_NE(quantity_error(text, "Pa").find("is not a finite number"), std::string::npos) << text;
  }
  EXPECT_NE(quantity_error("1e400", "Pa").find("too large"), std::string::npos);
  EXPECT_NE(quantity_error("1e300 GPa", "Pa").find("overflows"), std::string::npos);
}

TEST(Units, DimensionNamesAndSiExpressions) {
  EXPECT_EQ(dimension_name("Pa"), "pressure");
  EXPECT_EQ(dimension_name("m^3/s"), "volumetric flow rate");
  EXPECT_EQ(dimension_name("Pa*s"), "dynamic viscosity");
  EXPECT_EQ(dimension_name("kg/m^3"), "density");
  EXPECT_EQ(dimension_name(""), "dimensionless");
  EXPECT_EQ(dimension_name("kg*m^-5"), "kg*m^-5");
  EXPECT_EQ(si_expression(parse_unit("N").dimension), "kg*m*s^-2");
  EXPECT_EQ(parse_unit("(kg*m)/s^2").dimension, parse_unit("N").dimension);
  EXPECT_TRUE(close(parse_unit("ml").to_si(), 1e-6));
  EXPECT_TRUE(is_coherent_si("J/(kg*K)"));
  EXPECT_FALSE(is_coherent_si("mm"));
}

TEST(Units, DeclaringANonSiUnitIsAProgrammingError) {
  EXPECT_THROW(parse_quantity("1", "mm"), std::logic_error);
  EXPECT_THROW(parse_quantity("1", "furlong"), std::logic_error);
}

}  // namespace
}  // namespace valvesim::config
