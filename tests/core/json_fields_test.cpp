#include <gtest/gtest.h>

#include "phasebench/core/json_fields.h"

using namespace phasebench;
using nlohmann::json;

static std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonFields, RangeErrorsNameTheFieldAndRange) {
  json j = {{"lens", {{"f_number", 0}}}};
  auto msg = message_of([&] {
    JsonFields r(j, "");
    auto lens = r.object("lens", true);
    lens->number("f_number", 0.5, 128);
  });
  EXPECT_EQ(msg, "lens.f_number: 0 is out of range [0.5 ... 128]");
}

TEST(JsonFields, UnknownFieldsAreErrors) {
  json j = {{"focal_length_mm", 16}, {"focal_lenght_mm", 17}};
  auto msg = message_of([&] {
    JsonFields r(j, "lens");
    r.number("focal_length_mm", 1, 100);
    r.finish();
  });
  EXPECT_NE(msg.find("lens.focal_lenght_mm: unknown field"), std::string::npos) << msg;
}

TEST(JsonFields, TypeErrorsAndArrayElements) {
  json j = {{"x", "3"}, {"v", {1, 2, 300}}};
  EXPECT_NE(message_of([&] { JsonFields(j, "a").number("x", 0, 10); }).find("a.x: must be a number"), std::string::npos);
  EXPECT_EQ(message_of([&] { JsonFields(j, "a").numbers("v", 0, 100); }), "a.v[2]: 300 is out of range [0 ... 100]");
}

TEST(JsonFields, SyntaxErrorsGiveSourceAndPosition) {
  auto msg = message_of([] { parse_json("{\"a\": 1,, }", "cam.json"); });
  EXPECT_NE(msg.find("cam.json: invalid JSON at byte"), std::string::npos) << msg;
}

TEST(JsonFields, GridsSeedsAndCliNames) {
  const json j = {{"a", "0,4,8"}, {"b", "-4:10:2"}, {"c", {1, 2}}, {"seed", 18446744073709551615ull}, {"half", 1.5},
                  {"neg", -1}, {"bad", "1,x"}, {"max_atoms", 3}};
  JsonFields f(j, "restore", JsonFields::Naming::CliFlags);
  EXPECT_EQ(f.grid("a", -10, 10), (std::vector<double>{0, 4, 8}));
  EXPECT_EQ(f.grid("b", -10, 10), (std::vector<double>{-4, -2, 0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(f.grid("c", -10, 10), (std::vector<double>{1, 2}));
  EXPECT_EQ(f.unsigned_integer("seed"), 18446744073709551615ull);
  auto message = [&](auto fn) {
    try {
      fn();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { f.unsigned_integer("half"); }).find("restore --half: 1.5 is not a whole number"), std::string::npos);
  EXPECT_NE(message([&] { f.unsigned_integer("neg"); }).find("is negative"), std::string::npos);
  EXPECT_NE(message([&] { f.grid("bad", -10, 10); }).find("restore --bad: expected A:B:STEP"), std::string::npos);
  EXPECT_NE(message([&] { f.integer("max_atoms", 5, 8); }).find("restore --max-atoms: 3 is out of range"), std::string::npos);
  EXPECT_THROW(parse_number_grid("1:0:1", "x"), ConfigError);
  EXPECT_THROW(parse_number_grid("0:1:0", "x"), ConfigError);
  EXPECT_THROW(parse_number_grid("nan", "x"), ConfigError);
  EXPECT_THROW(parse_number_grid("", "x"), ConfigError);
  EXPECT_EQ(parse_number_grid("0:0.3:0.1", "x").size(), 4u);
}
