// Valid input: defaults, required/optional keys, units, typed access and locations.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "case_schema.hpp"

namespace valvesim::config {
namespace {

using testing::case_schema;
using testing::close;
using testing::kMinimalCase;

TEST(Parse, FillsDefaultsForEveryAbsentKey) {
  const Node root = parse_string(kMinimalCase, case_schema(), "case.yaml");
  EXPECT_EQ(root.string("name"), "valve");
  EXPECT_EQ(root.string("mesh"), "leaflets.msh");
  EXPECT_FALSE(root.boolean("restart"));
  EXPECT_EQ(root.string_list("outputs"), (std::vector<std::string>{"displacement", "stress"}));
  EXPECT_EQ(root.real_vector("axis"), (std::vector<double>{0, 0, 1}));
  EXPECT_EQ(root.real("opening_angle"), 0.5);

  const Node solid = root.section("solid");
  EXPECT_EQ(solid.path(), "solid");
  EXPECT_EQ(solid.real("thickness"), 0.5e-3);
  EXPECT_EQ(solid.integer("gauss_points"), 2);
  EXPECT_TRUE(solid.list("loads").empty());
  EXPECT_EQ(root.section("fluid").real("viscosity"), 3.5e-3);
  EXPECT_EQ(root.section("time").real("dt"), 1e-4);
  EXPECT_EQ(root.section("time").real("end"), 0.8);

  EXPECT_TRUE(root.given("mesh"));
  EXPECT_FALSE(root.given("name"));
  EXPECT_FALSE(solid.given("thickness"));
}

TEST(Parse, OptionalKeysAreAbsentUntilGiven) {
  const Node root = parse_string(kMinimalCase, case_schema(), "case.yaml");
  EXPECT_FALSE(root.has("monitor"));
  EXPECT_THROW(root.section("monitor"), std::logic_error);
  EXPECT_TRUE(root.has("name"));  // defaulted keys are always there

  const Node with_monitor =
      parse_string(std::string(kMinimalCase) + "monitor: {every: 5}\n", case_schema(), "case.yaml");
  ASSERT_TRUE(with_monitor.has("monitor"));
  EXPECT_EQ(with_monitor.section("monitor").integer("every"), 5);
  EXPECT_EQ(with_monitor.section("monitor").string("file"), "monitor.csv");

  const Node loads = parse_string(
      "mesh: m.msh\ntime: {end: 1}\n"
      "solid:\n  material: {type: fung}\n  loads:\n    - {name: a}\n"
      "    - {name: b, ramp_time: 20 ms}\n",
      case_schema(), "case.yaml");
  const auto items = loads.section("solid").list("loads");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_FALSE(items[0].has("ramp_time"));
  EXPECT_THROW(items[0].real("ramp_time"), std::logic_error);
  ASSERT_TRUE(items[1].has("ramp_time"));
  EXPECT_TRUE(close(items[1].real("ramp_time"), 0.02));
}

TEST(Parse, ConvertsUnitsAndReadsEveryType) {
  const char* yaml =
      "name: \"patient 7: aortic\"\n"
      "mesh: leaflets.msh\n"
      "restart: yes\n"
      "outputs: [stress]\n"
      "axis: [0, 1, 0]\n"
      "opening_angle: 30 deg\n"
      "solid:\n"
      "  thickness: 0.2 mm\n"
      "  gauss_points: +3\n"
      "  E11E11: 1.2 MPa\n"
      "  material: {type: svk, E: 1 MPa}\n"
      "fluid:\n"
      "  viscosity: 3.5 mPa*s\n"
      "  density: 1.06 g/cm^3\n"
      "  inflow: 450 ml/s\n"
      "time: {end: 800 ms, rho_inf: 0}\n";
  const Node root = parse_string(yaml, case_schema(), "case.yaml");
  EXPECT_EQ(root.string("name"), "patient 7: aortic");
  EXPECT_TRUE(root.boolean("restart"));
  EXPECT_EQ(root.string_list("outputs"), (std::vector<std::string>{"stress"}));
  EXPECT_EQ(root.real_vector("axis"), (std::vector<double>{0, 1, 0}));
  EXPECT_TRUE(close(root.real("opening_angle"), std::numbers::pi / 6));
  const Node solid = root.section("solid");
  EXPECT_TRUE(close(solid.real("thickness"), 2e-4));
  EXPECT_EQ(solid.integer("gauss_points"), 3);
  EXPECT_TRUE(close(solid.real("E11E11"), 1.2e6));
  const Node fluid = root.section("fluid");
  EXPECT_TRUE(close(fluid.real("viscosity"), 3.5e-3));
  EXPECT_TRUE(close(fluid.real("density"), 1060.0));
  EXPECT_TRUE(close(fluid.real("inflow"), 4.5e-4));
  EXPECT_TRUE(close(root.section("time").real("end"), 0.8));
  EXPECT_EQ(root.section("time").real("rho_inf"), 0.0);
}

TEST(Parse, EmptySectionTakesItsDefaults) {
  const Node root =
      parse_string(std::string(kMinimalCase) + "fluid: {}\nmonitor:\n", case_schema(), "c.yaml");
  EXPECT_EQ(root.section("fluid").real("density"), 1060.0);
  EXPECT_TRUE(root.given("fluid"));
  ASSERT_TRUE(root.has("monitor"));
  EXPECT_EQ(root.section("monitor").integer("every"), 10);
}

TEST(Parse, WherePointsAtTheKeyLine) {
  const char* yaml =
      "mesh: leaflets.msh\n"   // 1
      "time:\n"                // 2
      "  end: 0.8 s\n"         // 3
      "solid:\n"               // 4
      "  # a comment\n"        // 5
      "  thickness: 0.3 mm\n"  // 6
      "  loads:\n"             // 7
      "    - name: inner\n"    // 8
      "    - name: outer\n"    // 9
      "      value: 2 kPa\n"   // 10
      "  material:\n"          // 11
      "    type: svk\n"        // 12
      "    E: 2 MPa\n";        // 13
  const Node root = parse_string(yaml, case_schema(), "cases/p7.yaml");
  const Node solid = root.section("solid");
  const ErrorContext thickness = solid.where("thickness");
  EXPECT_EQ(thickness.file, "cases/p7.yaml");
  EXPECT_EQ(thickness.line, 6);
  EXPECT_EQ(thickness.field, "solid.thickness");
  EXPECT_EQ(thickness.value, "0.3 mm");
  EXPECT_EQ(solid.line(), 4);

  const auto loads = solid.list("loads");
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_EQ(loads[1].path(), "solid.loads[1]");
  EXPECT_EQ(loads[1].line(), 9);
  const ErrorContext name = loads[1].where("name");
  EXPECT_EQ(name.line, 9);
  EXPECT_EQ(name.field, "solid.loads[1].name");
  EXPECT_EQ(name.value, "outer");
  EXPECT_EQ(loads[1].where("value").line, 10);
  // A defaulted key points at its enclosing map, with the default as the value.
  EXPECT_EQ(loads[0].where("value").line, 8);
  EXPECT_EQ(loads[0].where("value").value, "0");
  const Node material = solid.section("material");
  EXPECT_EQ(material.alternative(), "svk");
  EXPECT_EQ(material.where("type").line, 12);
  EXPECT_EQ(material.where("E").line, 13);
  EXPECT_EQ(material.where("E").value, "2 MPa");

  // Later stages raise their own errors at that place.
  const Error e("node set 'outer' is not in the mesh", loads[1].where("name"),
                "use one of the node sets of leaflets.msh");
  EXPECT_NE(std::string(e.what()).find("cases/p7.yaml:9: field 'solid.loads[1].name' = outer"),
            std::string::npos)
      << e.what();
}

TEST(Parse, AccessMistakesAreProgrammingErrors) {
  const Node root = parse_string(kMinimalCase, case_schema(), "case.yaml");
  EXPECT_THROW(root.real("undeclared"), std::logic_error);
  EXPECT_THROW(root.has("undeclared"), std::logic_error);
  EXPECT_THROW(root.where("undeclared"), std::logic_error);
  EXPECT_THROW(root.integer("opening_angle"), std::logic_error);
  EXPECT_THROW(root.real("name"), std::logic_error);
  EXPECT_THROW(root.section("mesh"), std::logic_error);
  EXPECT_THROW(root.list("solid"), std::logic_error);
}

TEST(Parse, ReadsFilesAndNamesMissingOnes) {
  const auto path = std::filesystem::temp_directory_path() / "valvesim_config_parse_test.yaml";
  {
    std::ofstream out(path);
    out << kMinimalCase << "  thickness: 0.4 mm\n";
  }
  const Node root = parse_file(path.string(), case_schema());
  EXPECT_EQ(root.file(), path.string());
  EXPECT_TRUE(close(root.section("solid").real("thickness"), 4e-4));
  EXPECT_EQ(root.section("solid").where("thickness").line, 6);
  std::filesystem::remove(path);

  try {
    parse_file("/nonexistent/case.yaml", case_schema());
    FAIL() << "missing file accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, "/nonexistent/case.yaml");
    EXPECT_NE(std::string(e.what()).find("cannot open the case file"), std::string::npos);
  }
}

TEST(Parse, SchemaOutlivesTheCallersCopy) {
  Node root = [] {
    const Schema temporary = case_schema();
    return parse_string(kMinimalCase, temporary, "case.yaml");
  }();
  EXPECT_EQ(root.section("solid").section("material").schema().fields().size(), 2u);
  EXPECT_EQ(root.section("solid").where("thickness").field, "solid.thickness");
}

}  // namespace
}  // namespace valvesim::config
