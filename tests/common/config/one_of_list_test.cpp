// Polymorphic sections (one_of) and lists of sections.
#include <gtest/gtest.h>

#include <stdexcept>

#include "case_schema.hpp"

namespace valvesim::config {
namespace {

using testing::case_schema;
using testing::close;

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

bool contains(const Error& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

TEST(OneOf, DiscriminatorSelectsKeysAndDefaults) {
  const Node fung = parse_string(kHead + "solid:\n  material: {type: fung, c: 20 kPa}\n",
                                 case_schema(), "case.yaml")
                        .section("solid")
                        .section("material");
  EXPECT_EQ(fung.alternative(), "fung");
  EXPECT_EQ(fung.string("type"), "fung");
  EXPECT_TRUE(close(fung.real("c"), 2e4));
  EXPECT_EQ(fung.real_vector("b"), (std::vector<double>{1.0, 2.0, 0.5}));
  EXPECT_EQ(fung.real("rho"), 1100.0);  // common key, defaulted
  EXPECT_FALSE(fung.has("E"));          // belongs to svk
  EXPECT_THROW(fung.real("E"), std::logic_error);

  const Node svk = parse_string(kHead + "solid:\n  material:\n    type: svk\n    E: 1.5 MPa\n",
                                case_schema(), "case.yaml")
                       .section("solid")
                       .section("material");
  EXPECT_EQ(svk.alternative(), "svk");
  EXPECT_TRUE(close(svk.real("E"), 1.5e6));
  EXPECT_EQ(svk.real("nu"), 0.45);
  EXPECT_FALSE(svk.boolean("incompressible"));
  EXPECT_FALSE(svk.has("c"));
}

TEST(OneOf, MissingDiscriminatorNamesTheChoices) {
  const Error e = error_of(kHead + "solid:\n  thickness: 1 mm\n");
  EXPECT_EQ(e.where().field, "solid.material.type");
  EXPECT_EQ(e.where().line, 3);  // the enclosing 'solid' section
  EXPECT_TRUE(contains(e, "case.yaml:3: field 'solid.material.type'")) << e.what();
  EXPECT_TRUE(contains(e, "missing required key 'type' in section 'solid.material'")) << e.what();
  EXPECT_TRUE(contains(e, "Fix: add 'type: <fung|svk>' (constitutive law of the leaflets)"))
      << e.what();
}

TEST(OneOf, UnknownAlternativeSuggestsTheNearest) {
  const Error e = error_of(kHead + "solid:\n  material:\n    type: fnug\n");
  EXPECT_EQ(e.where().line, 5);
  EXPECT_EQ(e.where().field, "solid.material.type");
  EXPECT_EQ(e.where().value, "fnug");
  EXPECT_TRUE(contains(e, "unknown type 'fnug' in section 'solid.material'")) << e.what();
  EXPECT_TRUE(contains(e, "did you mean 'fung'? Choose one of: fung, svk")) << e.what();
}

TEST(OneOf, KeyOfAnotherAlternativeSaysWhichOne) {
  const Error e = error_of(kHead + "solid:\n  material:\n    type: fung\n    E: 1 MPa\n");
  EXPECT_EQ(e.where().line, 6);
  EXPECT_EQ(e.where().field, "solid.material.E");
  EXPECT_TRUE(contains(e,
                       "key 'E' is not valid in section 'solid.material' with type 'fung'; "
                       "it belongs to type 'svk'"))
      << e.what();
  EXPECT_TRUE(contains(e, "Fix: remove 'E' or set 'type: svk'")) << e.what();
  EXPECT_TRUE(contains(e, "allowed with type 'fung' are: rho, type, c, b, incompressible"))
      << e.what();
}

TEST(OneOf, UnknownKeyListsTheSelectedAlternativesKeys) {
  const Error e = error_of(kHead + "solid:\n  material: {type: svk, E: 1 MPa, nuu: 0.3}\n");
  EXPECT_EQ(e.where().line, 4);
  EXPECT_TRUE(contains(e, "unknown key 'nuu' in section 'solid.material' with type 'svk'"))
      << e.what();
  EXPECT_TRUE(contains(e, "did you mean 'nu'?")) << e.what();
}

TEST(OneOf, RequiredKeyOfTheAlternative) {
  const Error e = error_of(kHead + "solid:\n  material:\n    type: svk\n");
  EXPECT_EQ(e.where().line, 4);  // the 'material' key
  EXPECT_EQ(e.where().field, "solid.material.E");
  EXPECT_TRUE(contains(e, "missing required key 'E' in section 'solid.material'")) << e.what();
  EXPECT_TRUE(contains(e, "add 'E: <value in Pa>' (Young's modulus)")) << e.what();
}

TEST(OneOf, DiscriminatorMustBeText) {
  const Error e = error_of(kHead + "solid:\n  material: {type: [fung]}\n");
  EXPECT_TRUE(contains(e, "expects one of fung, svk, not a list")) << e.what();
  EXPECT_EQ(e.where().line, 4);
}

const char* const kLoads =
    "mesh: leaflets.msh\n"        // 1
    "time: {end: 1 s}\n"          // 2
    "solid:\n"                    // 3
    "  material: {type: fung}\n"  // 4
    "  loads:\n"                  // 5
    "    - name: ventricular\n"   // 6
    "      value: 16 kPa\n"       // 7
    "    - name: aortic\n"        // 8
    "      kind: traction\n"      // 9
    "      value: 10.7 kPa\n"     // 10
    "    - {name: hinge}\n";      // 11

TEST(Lists, ItemsAreValidatedAndHaveTheirPaths) {
  const Node solid = parse_string(kLoads, case_schema(), "case.yaml").section("solid");
  const std::vector<Node> loads = solid.list("loads");
  ASSERT_EQ(loads.size(), 3u);
  EXPECT_EQ(loads[0].path(), "solid.loads[0]");
  EXPECT_EQ(loads[2].path(), "solid.loads[2]");
  EXPECT_EQ(loads[0].string("name"), "ventricular");
  EXPECT_EQ(loads[0].string("kind"), "pressure");  // default
  EXPECT_TRUE(close(loads[0].real("value"), 16e3));
  EXPECT_EQ(loads[1].string("kind"), "traction");
  EXPECT_TRUE(close(loads[1].real("value"), 10.7e3));
  EXPECT_EQ(loads[2].real("value"), 0.0);
  EXPECT_EQ(loads[1].path("value"), "solid.loads[1].value");
  EXPECT_EQ(loads[1].where("value").line, 10);
  EXPECT_EQ(loads[2].where("name").line, 11);
}

TEST(Lists, ErrorInAnItemNamesItsIndexAndLine) {
  std::string yaml = kLoads;
  yaml.replace(yaml.find("10.7 kPa"), 8, "10.7 kg");
  const Error e = error_of(yaml);
  EXPECT_EQ(e.where().line, 10);
  EXPECT_EQ(e.where().field, "solid.loads[1].value");
  EXPECT_TRUE(contains(e,
                       "case.yaml:10: field 'solid.loads[1].value' = 10.7 kg: expects a "
                       "quantity in Pa (pressure); '10.7 kg' is a mass"))
      << e.what();
}

TEST(Lists, MissingKeyInAnItemPointsAtTheItem) {
  std::string yaml = kLoads;
  yaml.replace(yaml.find("name: aortic"), 12, "ramp_time: 1 s");
  const Error e = error_of(yaml);
  EXPECT_EQ(e.where().line, 8);
  EXPECT_EQ(e.where().field, "solid.loads[1].name");
  EXPECT_TRUE(contains(e, "missing required key 'name' in section 'solid.loads[1]'")) << e.what();
}

TEST(Lists, UnknownKeyInAnItem) {
  std::string yaml = kLoads;
  yaml.replace(yaml.find("kind: traction"), 14, "knid: traction");
  const Error e = error_of(yaml);
  EXPECT_EQ(e.where().line, 9);
  EXPECT_EQ(e.where().field, "solid.loads[1].knid");
  EXPECT_TRUE(contains(e, "did you mean 'kind'?")) << e.what();
  EXPECT_TRUE(contains(e, "in section 'solid.loads[1]' are: name, kind, value, ramp_time"))
      << e.what();
}

TEST(Lists, EmptyAndRequiredLists) {
  const Node empty = parse_string(kHead + "solid:\n  material: {type: fung}\n  loads: []\n",
                                  case_schema(), "case.yaml");
  EXPECT_TRUE(empty.section("solid").list("loads").empty());

  Schema probe;
  probe.string("node_set", required, "node set to monitor");
  Schema s;
  s.list("probes", probe, "monitoring probes", required);
  const Error absent = error_of("other: 1\n", s);
  EXPECT_TRUE(contains(absent, "unknown key 'other'")) << absent.what();
  const Error missing = error_of("{}\n", s);
  EXPECT_TRUE(contains(missing, "missing required key 'probes' at the top level"))
      << missing.what();
  const Error none = error_of("probes: []\n", s);
  EXPECT_EQ(none.where().field, "probes");
  EXPECT_EQ(none.where().line, 1);
  EXPECT_TRUE(contains(none, "needs at least one item")) << none.what();
  EXPECT_EQ(parse_string("probes:\n  - node_set: tip\n", s, "p.yaml").list("probes").size(), 1u);
}

TEST(Lists, ItemsMayThemselvesBePolymorphic) {
  Schema velocity;
  velocity.real("speed", required, "m/s", "inflow speed");
  Schema pressure;
  pressure.real("p", 0.0, "Pa", "pressure");
  Schema boundary;
  boundary.string("surface", required, "surface name")
      .one_of("type", "boundary condition", {{"velocity", velocity}, {"pressure", pressure}});
  Schema s;
  s.list("boundaries", boundary, "fluid boundary conditions");
  const Node root = parse_string(
      "boundaries:\n"
      "  - {surface: inlet, type: velocity, speed: 1.2 m/s}\n"
      "  - {surface: outlet, type: pressure}\n",
      s, "b.yaml");
  const auto items = root.list("boundaries");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].alternative(), "velocity");
  EXPECT_TRUE(close(items[0].real("speed"), 1.2));
  EXPECT_EQ(items[1].alternative(), "pressure");
  EXPECT_EQ(items[1].real("p"), 0.0);
  const Error e = error_of("boundaries:\n  - {surface: inlet, type: velocity}\n", s);
  EXPECT_EQ(e.where().field, "boundaries[0].speed");
  EXPECT_EQ(e.where().line, 2);
}

}  // namespace
}  // namespace valvesim::config
