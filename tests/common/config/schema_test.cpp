// Schema declaration: what it stores, and which declarations are programming errors.
#include <gtest/gtest.h>

#include <stdexcept>

#include "case_schema.hpp"

namespace valvesim::config {
namespace {

TEST(Schema, StoresDeclarationsInOrder) {
  Schema s;
  s.real("E", required, "Pa", "Young's modulus", Range::positive())
      .integer("steps", 3, "number of steps", {1, 10})
      .string("law", "fung", "material law", {"fung", "svk"})
      .real_vector("axis", {0, 0, 1}, 3, "", "axis");
  ASSERT_EQ(s.fields().size(), 4u);
  EXPECT_EQ(s.fields()[0].key, "E");
  EXPECT_EQ(s.fields()[0].presence, Presence::is_required);
  EXPECT_EQ(s.fields()[0].unit, "Pa");
  EXPECT_EQ(s.fields()[1].kind, Kind::integer);
  EXPECT_EQ(std::get<long>(s.fields()[1].default_value), 3);
  EXPECT_EQ(s.fields()[2].allowed, (std::vector<std::string>{"fung", "svk"}));
  EXPECT_EQ(std::get<std::vector<double>>(s.fields()[3].default_value),
            (std::vector<double>{0, 0, 1}));
  EXPECT_EQ(s.find("steps"), &s.fields()[1]);
  EXPECT_EQ(s.find("nope"), nullptr);
}

TEST(Schema, OneOfKeysAreOrderedAfterTheKeysDeclaredBeforeIt) {
  const Schema root = testing::case_schema();
  const Schema& material = *root.find("solid")->schema->find("material")->schema;
  std::vector<std::string> keys;
  for (const Field* f : material.ordered_fields("svk")) keys.push_back(f->key);
  EXPECT_EQ(keys, (std::vector<std::string>{"rho", "type", "E", "nu", "incompressible"}));
  EXPECT_TRUE(material.declares("c"));
  EXPECT_EQ(material.find("c"), nullptr);  // only in an alternative
  ASSERT_NE(material.alternatives(), nullptr);
  EXPECT_EQ(material.alternatives()->names(), (std::vector<std::string>{"fung", "svk"}));
  EXPECT_EQ(material.find("type")->allowed, (std::vector<std::string>{"fung", "svk"}));
}

TEST(Schema, DuplicateKeysAreProgrammingErrors) {
  Schema s;
  s.real("E", 1.0, "Pa", "modulus");
  EXPECT_THROW(s.real("E", 2.0, "Pa", "again"), std::logic_error);
  EXPECT_THROW(s.boolean("E", true, "as a flag"), std::logic_error);
  EXPECT_THROW(s.section("E", Schema{}, "as a section"), std::logic_error);

  Schema alternative;
  alternative.real("E", 1.0, "Pa", "clashes with the common key");
  EXPECT_THROW(s.one_of("type", "law", {{"a", alternative}}), std::logic_error);

  Schema t;
  t.one_of("type", "law", {{"a", Schema{}}});
  EXPECT_THROW(t.string("type", "a", "clashes with the discriminator"), std::logic_error);
  EXPECT_THROW(t.one_of("kind", "second one_of", {{"b", Schema{}}}), std::logic_error);

  Schema with_x;
  with_x.real("x", 1.0, "", "x of alternative b");
  Schema u;
  u.one_of("type", "law", {{"b", with_x}});
  EXPECT_THROW(u.real("x", 2.0, "", "clashes with an alternative's key"), std::logic_error);
}

TEST(Schema, InconsistentDeclarationsAreProgrammingErrors) {
  Schema s;
  EXPECT_THROW(s.real("nu", 0.7, "", "Poisson's ratio", Range{-1, 0.5, false, false}),
               std::logic_error);
  EXPECT_THROW(s.real("t", 1.0, "mm", "thickness in mm"), std::logic_error);
  EXPECT_THROW(s.real("t", 1.0, "parsec", "unknown unit"), std::logic_error);
  EXPECT_THROW(s.real("bad.key", 1.0, "", "dot in key"), std::logic_error);
  EXPECT_THROW(s.real("nohelp", 1.0, "", ""), std::logic_error);
  EXPECT_THROW(s.real("empty", 1.0, "", "empty range", Range{2.0, 1.0}), std::logic_error);
  EXPECT_THROW(s.integer("n", 0, "steps", {1, 10}), std::logic_error);
  EXPECT_THROW(s.string("law", "neo", "law", {"fung", "svk"}), std::logic_error);
  EXPECT_THROW(s.real_vector("axis", {0, 1}, 3, "", "axis"), std::logic_error);
  EXPECT_THROW(s.real_vector("axis", {0, -1, 0}, 3, "", "axis", Range::non_negative()),
               std::logic_error);
  Schema nested;
  nested.one_of("kind", "inner", {{"a", Schema{}}});
  EXPECT_THROW(s.one_of("type", "outer", {{"x", nested}}), std::logic_error);
  EXPECT_THROW(s.one_of("type", "no alternatives", {}), std::logic_error);
  EXPECT_TRUE(s.fields().empty()) << "a rejected declaration must not be stored";
}

TEST(Schema, RangesDescribeThemselves) {
  EXPECT_EQ((Range{-1, 0.5, false, false}.describe()), "(-1, 0.5)");
  EXPECT_EQ(Range::positive().describe("Pa"), "> 0 Pa");
  EXPECT_EQ(Range::closed(0, 1).describe(), "[0, 1]");
  EXPECT_EQ(Range{}.describe(), "any value");
  EXPECT_EQ((IntegerRange{1, 5}.describe()), "[1, 5]");
  EXPECT_EQ((IntegerRange{.min = 1}.describe()), ">= 1");
  EXPECT_TRUE(Range::positive().contains(1e-300));
  EXPECT_FALSE(Range::positive().contains(0.0));
  EXPECT_TRUE(Range::non_negative().contains(0.0));
}

}  // namespace
}  // namespace valvesim::config
