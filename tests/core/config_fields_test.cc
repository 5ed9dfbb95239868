#include "core/config_fields.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string_view>

#include "core/config_json.h"
#include "core/config_toml.h"
#include "error_of.h"

namespace lcagent::test_config {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

enum class Shape { kRound, kSquare };
std::string EnumName(Shape s) { return s == Shape::kRound ? "round" : "square"; }
void ParseEnum(std::string_view name, Shape* s) {
  if (name == "round") *s = Shape::kRound;
  else if (name == "square") *s = Shape::kSquare;
  else throw Error("unknown shape '" + std::string(name) + "'; use round or square");
}

struct Inner {
  double size = 1.5;
  bool on = false;
};
template <class V>
void VisitFields(Inner& c, V&& v) {
  v("size", c.size, "a size");
  v("on", c.on, "a switch");
}

struct Outer {
  std::string name = "a";
  int count = 3;
  uint64_t seed = 7;
  Shape shape = Shape::kRound;
  std::string model;  // "model_dir" in files written before the rename
  Inner inner;
};
template <class V>
void VisitFields(Outer& c, V&& v) {
  v("name", c.name, "a name");
  v("count", c.count, "a count");
  v("seed", c.seed, "a seed");
  v("shape", c.shape, "a shape");
  v("model", c.model, "a path", {nullptr, "model_dir"});
  v("inner", c.inner, "nested");
}

Outer NonDefault() {
  Outer c;
  c.name = "b";
  c.count = -4;
  c.seed = 18446744073709551615ull;
  c.shape = Shape::kSquare;
  c.model = "/m";
  c.inner.size = 0.1;
  c.inner.on = true;
  return c;
}

void ExpectSame(const Outer& a, const Outer& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.shape, b.shape);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.inner.size, b.inner.size);
  EXPECT_EQ(a.inner.on, b.inner.on);
}

Outer FromJson(const nlohmann::json& j) {
  Outer c;
  FieldsFromJson(j, c, "cfg.json");
  return c;
}

Outer FromToml(const std::string& text) {
  Outer c;
  FieldsFromToml(toml::parse(text), c, "cfg.toml");
  return c;
}

TEST(ConfigFields, CountsTheListedFields) {
  EXPECT_EQ(FieldCount<Outer>(), 6u);
  EXPECT_EQ(FieldCount<Inner>(), 2u);
  EXPECT_TRUE(kHasFields<Outer>);
  EXPECT_FALSE(kHasFields<int>);
  EXPECT_EQ(DashedKey("max_new_tokens"), "max-new-tokens");
}

TEST(ConfigJson, WritesEveryFieldAndReadsItBack) {
  const nlohmann::json j = FieldsToJson(NonDefault());
  EXPECT_EQ(j.size(), 6u);
  EXPECT_EQ(j["shape"], "square");
  EXPECT_EQ(j["inner"]["on"], true);
  EXPECT_FALSE(j.contains("model_dir"));
  ExpectSame(FromJson(nlohmann::json::parse(j.dump())), NonDefault());
}

TEST(ConfigJson, AbsentKeysKeepTheirValues) {
  const Outer c = FromJson({{"inner", {{"on", true}}}});
  EXPECT_EQ(c.count, 3);
  EXPECT_EQ(c.inner.size, 1.5);
  EXPECT_TRUE(c.inner.on);
}

TEST(ConfigJson, RefusesUnknownKeysNamingSourceAndKey) {
  EXPECT_THAT(ErrorOf([] { FromJson({{"cont", 1}}); }), AllOf(HasSubstr("cfg.json"), HasSubstr("unknown key \"cont\"")));
  EXPECT_THAT(ErrorOf([] { FromJson({{"inner", {{"sise", 1.0}}}}); }),
              AllOf(HasSubstr("cfg.json"), HasSubstr("unknown key \"inner.sise\""), HasSubstr("size, on")));
}

TEST(ConfigJson, RefusesWrongTypesNamingTheKey) {
  EXPECT_THAT(ErrorOf([] { FromJson({{"count", "3"}}); }),
              AllOf(HasSubstr("cfg.json"), HasSubstr("\"count\" must be an integer"), HasSubstr("\"3\"")));
  EXPECT_THAT(ErrorOf([] { FromJson({{"count", 2.5}}); }), HasSubstr("\"count\" must be an integer"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"count", 1ll << 40}}); }), HasSubstr("in the range of its type"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"seed", -1}}); }), HasSubstr("\"seed\" must be an integer in the range"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"inner", {{"on", 1}}}}); }), HasSubstr("\"inner.on\" must be true or false"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"inner", {{"size", "big"}}}}); }), HasSubstr("\"inner.size\" must be a number"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"name", 3}}); }), HasSubstr("\"name\" must be a string"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"inner", 3}}); }), HasSubstr("\"inner\" must be a JSON object"));
  EXPECT_THAT(ErrorOf([] { FromJson(nlohmann::json::array()); }), HasSubstr("must be a JSON object"));
  EXPECT_THAT(ErrorOf([] { FromJson({{"shape", "oval"}}); }),
              AllOf(HasSubstr("\"shape\""), HasSubstr("unknown shape 'oval'")));
  EXPECT_EQ(FromJson({{"inner", {{"size", 2}}}}).inner.size, 2.0);  // an integer is a number
}

TEST(ConfigJson, ReadsTheLegacyNameButNeverWritesIt) {
  EXPECT_EQ(FromJson({{"model_dir", "/old"}}).model, "/old");
  EXPECT_THAT(ErrorOf([] { FromJson({{"model_dir", "/old"}, {"model", "/new"}}); }),
              AllOf(HasSubstr("\"model\""), HasSubstr("\"model_dir\"")));
  EXPECT_THAT(ErrorOf([] { FromJson({{"model_dir", 1}}); }), HasSubstr("\"model_dir\" must be a string"));
}

TEST(ConfigToml, WritesEveryFieldAndReadsItBack) {
  Outer c = NonDefault();
  c.seed = 9007199254740993ull;  // TOML integers are signed 64-bit
  std::ostringstream text;
  text << FieldsToToml(c);
  ExpectSame(FromToml(text.str()), c);
  EXPECT_THAT(ErrorOf([] { FieldsToToml(NonDefault()); }), HasSubstr("seed"));
}

TEST(ConfigToml, RefusesUnknownKeysAndWrongTypes) {
  EXPECT_THAT(ErrorOf([] { FromToml("cont = 1\n"); }), AllOf(HasSubstr("cfg.toml"), HasSubstr("unknown key cont")));
  EXPECT_THAT(ErrorOf([] { FromToml("[inner]\nsise = 1.0\n"); }), HasSubstr("unknown key inner.sise"));
  EXPECT_THAT(ErrorOf([] { FromToml("count = \"two\"\n"); }), HasSubstr("count must be an integer"));
  EXPECT_THAT(ErrorOf([] { FromToml("count = 2.0\n"); }), HasSubstr("count must be an integer"));
  EXPECT_THAT(ErrorOf([] { FromToml("seed = -1\n"); }), HasSubstr("seed must be an integer in the range"));
  EXPECT_THAT(ErrorOf([] { FromToml("inner = 1\n"); }), HasSubstr("inner must be a table"));
  EXPECT_THAT(ErrorOf([] { FromToml("shape = \"oval\"\n"); }), HasSubstr("unknown shape 'oval'"));
  EXPECT_EQ(FromToml("[inner]\nsize = 2\n").inner.size, 2.0);
  EXPECT_EQ(FromToml("model_dir = \"/old\"\n").model, "/old");
  EXPECT_THAT(ErrorOf([] { FromToml("model_dir = \"/old\"\nmodel = \"/new\"\n"); }), HasSubstr("keep model"));
}

}  // namespace
}  // namespace lcagent::test_config
