// Every kind of input error names the file, the line, the field, the value and the fix.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "case_schema.hpp"

namespace valvesim::config {
namespace {

using testing::case_schema;

// Two valid lines every case below starts with, so line numbers start at 3.
const std::string kHead = "mesh: leaflets.msh\ntime: {end: 1 s}\n";

Error error_of(const std::string& yaml, const Schema& schema = case_schema()) {
  try {
    parse_string(yaml, schema, "case.yaml");
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << yaml;
  return Error("no error");
}

// The message holds file:line, the field path and every fragment in `parts`.
void expect_error(const std::string& yaml, int line, const std::string& field,
                  std::initializer_list<std::string> parts) {
  const Error e = error_of(yaml);
  const std::string message = e.what();
  SCOPED_TRACE(message);
  EXPECT_EQ(e.where().file, "case.yaml");
  EXPECT_EQ(e.where().line, line);
  EXPECT_EQ(e.where().field, field);
  EXPECT_NE(message.find("case.yaml:" + std::to_string(line) + ": "), std::string::npos);
  if (!field.empty()) {
    EXPECT_NE(message.find("field '" + field + "'"), std::string::npos);
  }
  EXPECT_FALSE(e.fix().empty());
  for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << part;
}

TEST(Errors, YamlSyntaxErrorGivesTheLine) {
  expect_error(kHead + "solid:\n  thickness: [1 mm,\n  gauss_points: 2\n", 5, "",
               {"YAML syntax error", "Fix: correct the YAML near this line"});
  expect_error(kHead + "name: a: b\n", 3, "", {"YAML syntax error: illegal map value"});
  expect_error(kHead + "solid:\n  thickness: 1 mm\n gauss_points: 2\n", 5, "",
               {"YAML syntax error"});
}

TEST(Errors, UnknownKeyNamesTheNearestAndTheValidKeys) {
  expect_error(
      kHead + "solid:\n  material: {type: fung}\n  thicknes: 0.4 mm\n", 5, "solid.thicknes",
      {"unknown key 'thicknes' in section 'solid'", "= 0.4 mm", "did you mean 'thickness'?",
       "keys allowed in section 'solid' are: thickness, gauss_points, E11E11, "
       "material, loads"});
  expect_error(kHead + "Mesh2: x\n", 3, "Mesh2", {"unknown key 'Mesh2' at the top level"});
  // Keys are case-sensitive; the suggestion shows the right spelling.
  expect_error(kHead + "fluid:\n  Viscosity: 3 mPa*s\n", 4, "fluid.Viscosity",
               {"did you mean 'viscosity'?"});
  // Nothing close: no guess, but still the list.
  const std::string message = error_of(kHead + "zzzzzz: 1\n").what();
  EXPECT_EQ(message.find("did you mean"), std::string::npos) << message;
  EXPECT_NE(message.find("name, mesh, restart"), std::string::npos) << message;
}

TEST(Errors, WrongTypeSaysWhatIsExpected) {
  expect_error(kHead + "solid:\n  thickness: [1, 2]\n", 4, "solid.thickness",
               {"expects a number in m (length), not a list", "= [1, 2]"});
  expect_error(kHead + "solid:\n  thickness: thin\n", 4, "solid.thickness",
               {"expects a quantity in m (length); 'thin' is not a number",
                "Fix: write a number in m, or a number with a unit of length such as '0.5 mm'"});
  expect_error(kHead + "solid:\n  gauss_points: two\n", 4, "solid.gauss_points",
               {"expects an integer", "Fix: write a whole number such as 3"});
  expect_error(kHead + "restart: maybe\n", 3, "restart",
               {"expects true or false", "Fix: write true or false"});
  expect_error(kHead + "name: {first: a}\n", 3, "name", {"expects a text value, not a section"});
  expect_error(kHead + "outputs: stress\n", 3, "outputs",
               {"expects a list of text values", "[a, b]"});
  expect_error(kHead + "axis: 1\n", 3, "axis", {"expects a list of 3 numbers", "[0, 0, 1]"});
}

TEST(Errors, IntegersNeedIntegerSyntax) {
  expect_error(kHead + "solid:\n  gauss_points: 3.0\n", 4, "solid.gauss_points",
               {"expects an integer, written without decimal point or exponent", "= 3.0"});
  expect_error(kHead + "solid:\n  gauss_points: 1e1\n", 4, "solid.gauss_points",
               {"without decimal point or exponent"});
  expect_error(kHead + "solid:\n  gauss_points: 99999999999999999999\n", 4, "solid.gauss_points",
               {"too large for an integer"});
}

TEST(Errors, OutOfRangeStatesTheRange) {
  expect_error(kHead.substr(0, 19) + "time:\n  end: 1\n  rho_inf: 1.5\n", 4, "time.rho_inf",
               {"is out of range [0, 1]", "Fix: choose a value in [0, 1]",
                "spectral radius at infinite frequency"});
  expect_error(kHead + "solid:\n  thickness: -0.1 mm\n", 4, "solid.thickness",
               {"is out of range > 0 m", "(it is -0.0001 m in SI units)", "choose a value > 0 m"});
  expect_error(kHead + "solid:\n  gauss_points: 7\n", 4, "solid.gauss_points",
               {"is out of range [1, 5]", "choose a value in [1, 5]"});
  expect_error(kHead + "solid:\n  material: {type: svk, E: 1 MPa, nu: 0.5}\n", 4,
               "solid.material.nu", {"is out of range (-1, 0.5)"});
}

TEST(Errors, NotAnAllowedValueListsThemAndSuggests) {
  expect_error(kHead +
                   "solid:\n  material: {type: fung}\n  loads:\n"
                   "    - name: inner\n      kind: presure\n",
               7, "solid.loads[0].kind",
               {"'presure' is not an allowed value", "did you mean 'pressure'?",
                "Choose one of: pressure, traction"});
}

TEST(Errors, WrongVectorLength) {
  expect_error(kHead + "axis: [0, 1]\n", 3, "axis",
               {"expects 3 values, got 2", "give exactly 3 values", "valve axis"});
}

TEST(Errors, ElementErrorsPointAtTheElement) {
  expect_error(kHead + "axis:\n  - 0\n  - 1 mm\n  - 0\n", 5, "axis[1]",
               {"expects a plain number without a unit", "= 1 mm"});
}

TEST(Errors, MissingRequiredKey) {
  expect_error("name: x\ntime: {end: 1}\n", 1, "mesh",
               {"missing required key 'mesh' at the top level",
                "Fix: add 'mesh: <value>' (path of the leaflet mesh)"});
  expect_error(
      "mesh: m.msh\n\ntime:\n  dt: 1 ms\n", 3, "time.end",
      {"missing required key 'end' in section 'time'", "add 'end: <value in s>' (end time)"});
  // A required section that is absent altogether.
  expect_error("mesh: m.msh\nsolid:\n  material: {type: fung}\n", 1, "time",
               {"missing required key 'time' at the top level", "add 'time: {...}'"});
}

TEST(Errors, ValueWhereASectionIsExpected) {
  expect_error(kHead + "solid: 3\n", 3, "solid",
               {"expects a section (a map of 'key: value' lines), not the value '3'",
                "indented on the lines below it"});
  expect_error(kHead + "solid: [a, b]\n", 3, "solid", {"expects a section", "not a list"});
  expect_error("- a\n- b\n", 1, "", {"the case file must be a map"});
}

TEST(Errors, NonFiniteRealsAreRejected) {
  expect_error(kHead + "solid:\n  E11E11: .nan\n", 4, "solid.E11E11",
               {"'.nan' is not a finite number"});
  expect_error(kHead + "solid:\n  E11E11: -.inf\n", 4, "solid.E11E11",
               {"'-.inf' is not a finite number"});
  expect_error(kHead + "solid:\n  E11E11: inf Pa\n", 4, "solid.E11E11", {"not a finite number"});
}

TEST(Errors, UnitOfTheWrongDimension) {
  expect_error(kHead + "solid:\n  thickness: 1.2 MPa\n", 4, "solid.thickness",
               {"expects a quantity in m (length); '1.2 MPa' is a pressure"});
  expect_error(kHead + "fluid:\n  inflow: 450 ml\n", 4, "fluid.inflow",
               {"m^3/s (volumetric flow rate); '450 ml' is a volume", "'450 ml/s'"});
  expect_error("mesh: m.msh\ntime: {end: 1, rho_inf: 0.5 s}\n", 2, "time.rho_inf",
               {"without a unit"});
}

TEST(Errors, KeyGivenTwice) {
  expect_error(
      kHead + "name: a\nrestart: true\nname: b\n", 5, "name",
      {"key 'name' is given twice at the top level (first on line 3)", "remove one of the two"});
}

TEST(Errors, KeyWithoutValue) {
  expect_error(kHead + "solid:\n  thickness:\n", 4, "solid.thickness",
               {"has no value", "remove the key to use the default 0.0005"});
}

TEST(Errors, ListExpectedOrItemNotAMap) {
  expect_error(kHead + "solid:\n  material: {type: fung}\n  loads: {name: a}\n", 5, "solid.loads",
               {"expects a list of sections", "'- key: value'"});
  expect_error(kHead + "solid:\n  material: {type: fung}\n  loads:\n    - inner\n", 6,
               "solid.loads[0]", {"expects each item of 'loads' to be a section"});
}

}  // namespace
}  // namespace valvesim::config
