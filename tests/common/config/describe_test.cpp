// describe() documents the schema; resolved_yaml() writes what was used and reads back.
#include <gtest/gtest.h>

#include <functional>

#include "case_schema.hpp"

namespace valvesim::config {
namespace {

using testing::case_schema;

// Calls `visit` for every field of `schema`, its alternatives and nested schemas.
void for_each_field(const Schema& schema, const std::function<void(const Field&)>& visit) {
  for (const Field& field : schema.fields()) {
    visit(field);
    if (field.schema) for_each_field(*field.schema, visit);
  }
  if (const OneOf* part = schema.alternatives()) {
    visit(part->discriminator);
    for (const auto& alternative : part->alternatives) for_each_field(*alternative.second, visit);
  }
}

TEST(Describe, ListsEveryKeyWithDefaultUnitAndHelp) {
  const Schema schema = case_schema();
  const std::string text = describe(schema);
  int keys = 0;
  for_each_field(schema, [&](const Field& field) {
    ++keys;
    EXPECT_NE(text.find(field.key + ":"), std::string::npos) << field.key;
    EXPECT_NE(text.find(field.help), std::string::npos) << field.help;
    if (!field.unit.empty()) {
      EXPECT_NE(text.find(field.unit + " (" + dimension_name(field.unit) + ")"), std::string::npos)
          << field.key;
    }
  });
  EXPECT_EQ(keys, 34);
  SCOPED_TRACE(text);
  // Defaults in SI, required and optional markers, types, ranges and allowed values.
  EXPECT_NE(text.find("thickness: 0.0005"), std::string::npos);
  EXPECT_NE(text.find("# real, m (length), > 0: leaflet thickness"), std::string::npos);
  EXPECT_NE(text.find("mesh: <required>"), std::string::npos);
  EXPECT_NE(text.find("ramp_time: <optional>"), std::string::npos);
  EXPECT_NE(text.find("gauss_points: 2"), std::string::npos);
  EXPECT_NE(text.find("# integer, [1, 5]: Gauss points through the thickness"), std::string::npos);
  EXPECT_NE(text.find("kind: pressure"), std::string::npos);
  EXPECT_NE(text.find("one of {pressure, traction}"), std::string::npos);
  EXPECT_NE(text.find("axis: [0, 0, 1]"), std::string::npos);
  EXPECT_NE(text.find("outputs: [displacement, stress]"), std::string::npos);
  EXPECT_NE(text.find("rho_inf: 0.5"), std::string::npos);
  EXPECT_NE(text.find("real, [0, 1]: spectral radius"), std::string::npos);
  EXPECT_NE(text.find("nu: 0.45"), std::string::npos);
  EXPECT_NE(text.find("(-1, 0.5)"), std::string::npos);
  EXPECT_NE(text.find("restart: false"), std::string::npos);
  // one_of: the discriminator and one commented block per alternative.
  EXPECT_NE(text.find("type: <required>"), std::string::npos);
  EXPECT_NE(text.find("one of {fung, svk}, selects the keys below"), std::string::npos);
  EXPECT_NE(text.find("    # with type: fung\n    # c: 10000"), std::string::npos);
  EXPECT_NE(text.find("    # with type: svk\n    # E: <required>"), std::string::npos);
  // A list shows one commented item template; an optional section is commented out.
  EXPECT_NE(text.find("\n    # - name: <required>"), std::string::npos);
  EXPECT_NE(text.find("\n    #   kind: pressure"), std::string::npos);
  EXPECT_NE(text.find("\n# monitor:"), std::string::npos);
  EXPECT_NE(text.find("\n#   every: 10"), std::string::npos);
  EXPECT_NE(text.find("section, optional: probe output"), std::string::npos);
}

TEST(Describe, AllDefaultSchemaDescribesAValidCase) {
  Schema inner;
  inner.real("dt", 1e-4, "s", "time step").integer("steps", 10, "number of steps");
  Schema item;
  item.string("name", "x", "item name");
  Schema s;
  s.string("title", "my case: aortic", "title")
      .real_vector("axis", {0, 0, 1}, 3, "", "axis")
      .string_list("tags", {}, "tags")
      .section("time", inner, "time integration")
      .list("items", item, "items");
  const Node node = parse_string(describe(s), s, "defaults.yaml");
  EXPECT_EQ(node.string("title"), "my case: aortic");
  EXPECT_EQ(node.section("time").real("dt"), 1e-4);
  EXPECT_EQ(node.section("time").integer("steps"), 10);
  EXPECT_TRUE(node.list("items").empty());
  EXPECT_TRUE(node.string_list("tags").empty());
}

// Compares two resolved maps value by value through the schema.
void expect_same(const Node& a, const Node& b) {
  ASSERT_EQ(a.alternative(), b.alternative()) << a.path();
  for (const Field* field : a.schema().ordered_fields(a.alternative())) {
    const std::string& key = field->key;
    SCOPED_TRACE(a.path(key));
    ASSERT_EQ(a.has(key), b.has(key));
    if (!a.has(key)) continue;
    switch (field->kind) {
      case Kind::real:
        EXPECT_EQ(a.real(key), b.real(key));
        break;
      case Kind::integer:
        EXPECT_EQ(a.integer(key), b.integer(key));
        break;
      case Kind::boolean:
        EXPECT_EQ(a.boolean(key), b.boolean(key));
        break;
      case Kind::string:
        EXPECT_EQ(a.string(key), b.string(key));
        break;
      case Kind::real_vector:
        EXPECT_EQ(a.real_vector(key), b.real_vector(key));
        break;
      case Kind::string_list:
        EXPECT_EQ(a.string_list(key), b.string_list(key));
        break;
      case Kind::section:
        expect_same(a.section(key), b.section(key));
        break;
      case Kind::list: {
        const auto xs = a.list(key);
        const auto ys = b.list(key);
        ASSERT_EQ(xs.size(), ys.size());
        for (std::size_t i = 0; i < xs.size(); ++i) expect_same(xs[i], ys[i]);
        break;
      }
    }
  }
}

const char* const kFullCase =
    "name: \"patient 7: 'aortic' \\\"TAVI\\\"\"\n"
    "mesh: data/p7 leaflets.msh\n"
    "restart: on\n"
    "outputs: [stress, \"yes\", \"\"]\n"
    "axis: [0.1, -0.2, 0.97]\n"
    "opening_angle: 33.3 deg\n"
    "solid:\n"
    "  thickness: 0.37 mm\n"
    "  E11E11: 1e-9 GPa\n"
    "  material:\n"
    "    type: svk\n"
    "    E: 1.3 MPa\n"
    "  loads:\n"
    "    - name: ventricular\n"
    "      value: -16 kPa\n"
    "      ramp_time: 12 ms\n"
    "    - {name: hinge}\n"
    "fluid:\n"
    "  viscosity: 3.7 mPa*s\n"
    "  inflow: 1 L/min\n"
    "time:\n"
    "  end: 0.8 s\n"
    "  dt: 12.5 us\n"
    "monitor: {every: 3}\n";

TEST(Resolved, RoundTripsThroughParseToTheSameValues) {
  const Schema schema = case_schema();
  const Node original = parse_string(kFullCase, schema, "case.yaml");
  const std::string text = resolved_yaml(original);
  SCOPED_TRACE(text);
  const Node again = parse_string(text, schema, "resolved.yaml");
  expect_same(original, again);
  EXPECT_EQ(again.string("name"), "patient 7: 'aortic' \"TAVI\"");
  EXPECT_EQ(again.string_list("outputs"), (std::vector<std::string>{"stress", "yes", ""}));
  // From the second pass on (where every key is given) the text is a fixed point.
  const std::string text_again = resolved_yaml(again);
  const std::string text_third = resolved_yaml(parse_string(text_again, schema, "resolved.yaml"));
  EXPECT_EQ(text_again, text_third);
  EXPECT_EQ(text_again.find("# default"), std::string::npos);
  EXPECT_EQ(text_again.find(", default"), std::string::npos);
}

TEST(Resolved, WritesDefaultsInSiAndMarksThem) {
  const Node node = parse_string(kFullCase, case_schema(), "case.yaml");
  const std::string text = resolved_yaml(node);
  SCOPED_TRACE(text);
  EXPECT_NE(text.find("# Resolved configuration of case.yaml"), std::string::npos);
  EXPECT_NE(text.find("thickness: 0.00037"), std::string::npos);
  EXPECT_NE(text.find("E: 1300000"), std::string::npos);
  EXPECT_NE(text.find("nu: 0.45"), std::string::npos);
  EXPECT_NE(text.find("# default"), std::string::npos);
  EXPECT_NE(text.find("gauss_points: 2"), std::string::npos);
  EXPECT_NE(text.find("    - name: hinge"), std::string::npos);
  EXPECT_NE(text.find("# ramp_time: <optional, not given>"), std::string::npos);
  EXPECT_NE(text.find("density: 1060"), std::string::npos);
  EXPECT_NE(text.find("dt: 1.25e-5"), std::string::npos);
  EXPECT_NE(text.find("restart: true"), std::string::npos);
}

TEST(Resolved, MinimalCaseRoundTrips) {
  const Schema schema = case_schema();
  const Node original = parse_string(testing::kMinimalCase, schema, "case.yaml");
  const Node again = parse_string(resolved_yaml(original), schema, "resolved.yaml");
  expect_same(original, again);
  EXPECT_FALSE(again.has("monitor"));
}

}  // namespace
}  // namespace valvesim::config
