// The number convention and the JSON writer of waco/foxglove/json_schema.hpp.
#include "waco/foxglove/json_schema.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "waco/common/base64.hpp"

namespace waco::foxglove {
namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}

double RoundTrip(double v) {
  JsonWriter w;
  w.BeginObject().Key("v").Number(v).EndObject();
  const Json j = ParseMessage(w.text(), "test");
  return Fields(j, "test").Number("v");
}

TEST(JsonNumbers, AwkwardDoublesRoundTripBitForBit) {
  const double awkward[] = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            0.1,
                            1.0 / 3.0,
                            1e308,
                            -1e308,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::lowest(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::denorm_min(),
                            -std::numeric_limits<double>::denorm_min(),
                            4.9406564584124654e-324 * 12345,   // a subnormal with several digits
                            9007199254740993.0,                // 2^53 + 1 rounds to 2^53
                            123456789012345680.0,              // printed without an exponent
                            1e21,
                            1e-7,
                            std::nextafter(1.0, 2.0)};
  for (double v : awkward) EXPECT_EQ(Bits(RoundTrip(v)), Bits(v)) << v;
}

TEST(JsonNumbers, RandomBitPatternsRoundTripBitForBit) {
  std::mt19937_64 rng(20261222);   // fixed seed: the same patterns every run
  int tested = 0;
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t b = rng();
    double v;
    std::memcpy(&v, &b, sizeof(v));
    if (!std::isfinite(v)) continue;
    ASSERT_EQ(Bits(RoundTrip(v)), b) << v;
    ++tested;
  }
  EXPECT_GT(tested, 190000);
}

TEST(JsonNumbers, NonFiniteAsTexts) {
  JsonWriter w;
  w.BeginArray().Number(std::numeric_limits<double>::quiet_NaN()).Number(std::numeric_limits<double>::infinity());
  w.Number(-std::numeric_limits<double>::infinity()).EndArray();
  EXPECT_EQ(w.text(), R"(["NaN","Infinity","-Infinity"])");
  EXPECT_TRUE(std::isnan(RoundTrip(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(RoundTrip(-std::numeric_limits<double>::signaling_NaN())));
  EXPECT_EQ(RoundTrip(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
  EXPECT_EQ(RoundTrip(-std::numeric_limits<double>::infinity()), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(NumberJson(std::numeric_limits<double>::infinity()), Json(kInfinityText));
}

TEST(JsonWriter, TextEqualsNlohmannDump) {
  JsonWriter w;
  w.BeginObject().Key("a").Number(-0.0).Key("b").Number(2.0).Key("c").BeginArray().Int(-3).UInt(4).Bool(true).Null();
  w.EndArray().Key("d").String("quote \" and \\ and \n").Key("e").BeginObject().EndObject().EndObject();
  const Json doc = {{"a", -0.0}, {"b", 2.0}, {"c", {-3, 4u, true, nullptr}}, {"d", "quote \" and \\ and \n"},
                    {"e", Json::object()}};
  EXPECT_EQ(Json::parse(w.text()), doc);
  EXPECT_EQ(w.text(), R"({"a":-0.0,"b":2.0,"c":[-3,4,true,null],"d":"quote \" and \\ and \n","e":{}})");
}

TEST(JsonWriter, Int64ExtremesAreExact) {
  JsonWriter w;
  w.BeginObject().Key("max").Int(std::numeric_limits<std::int64_t>::max());
  w.Key("min").Int(std::numeric_limits<std::int64_t>::min()).Key("u").UInt(std::numeric_limits<std::uint64_t>::max());
  w.EndObject();
  const Json j = ParseMessage(w.text(), "test");
  const Fields f(j, "test");
  EXPECT_EQ(f.Int64("max"), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(f.Int64("min"), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(f.UInt("u", std::numeric_limits<std::uint64_t>::max()), std::numeric_limits<std::uint64_t>::max());
  EXPECT_THROW(f.Int64("u"), DecodeError);
}

TEST(Fields, ErrorsNameMessageFieldAndValue) {
  const Json j = Json::parse(R"({"t_s": "soon", "n": -1, "xs": [1, "x"], "o": {"k": true}})");
  const Fields f(j, "waco.Test");
  const auto message = [](const std::function<void()>& fn) {
    try {
      fn();
    } catch (const DecodeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { f.Number("t_s"); }),
            "waco.Test: field 't_s' = \"soon\": expected a number (or \"NaN\", \"Infinity\", \"-Infinity\")");
  EXPECT_EQ(message([&] { f.UInt("n", 10); }), "waco.Test: field 'n' = -1: expected an integer within 0..10");
  EXPECT_EQ(message([&] { f.Numbers<2>("xs"); }),
            "waco.Test: field 'xs[1]' = \"x\": expected a number (or \"NaN\", \"Infinity\", \"-Infinity\")");
  EXPECT_EQ(message([&] { f.Numbers<3>("xs"); }), "waco.Test: field 'xs' = [1,\"x\"]: expected an array of 3 items");
  EXPECT_EQ(message([&] { f.Object("o").String("k"); }), "waco.Test: field 'o.k' = true: expected a string");
  EXPECT_EQ(message([&] { f.Get("missing"); }), "waco.Test: field 'missing' is missing");
}

TEST(ParseMessage, RefusesBrokenAndDeepText) {
  EXPECT_THROW(ParseMessage("{\"a\": ", "waco.Test"), DecodeError);
  EXPECT_THROW(ParseMessage(std::string(100, '[') + std::string(100, ']'), "waco.Test"), DecodeError);
  try {
    ParseMessage("{\"a\": tru}", "waco.Test");
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("waco.Test: not JSON at byte"), std::string::npos) << e.what();
  }
}

TEST(Schemas, ObjectSchemaRequiresEveryProperty) {
  const Json s = Json::parse(SchemaText(ObjectSchema("waco.T", "d", {{"a", NumberSchema("")}, {"b", BooleanSchema("")}})));
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["title"], "waco.T");
  EXPECT_EQ(s["required"], Json({"a", "b"}));
  EXPECT_EQ(s["properties"]["a"]["oneOf"][1]["enum"], Json({"NaN", "Infinity", "-Infinity"}));
  EXPECT_EQ(TimeJson(12.5), Json({{"sec", 12}, {"nsec", 500000000}}));
  EXPECT_EQ(TimeJson(-1.0), Json({{"sec", 0}, {"nsec", 0}}));
}

TEST(Base64, KnownVectorsAndRoundTrip) {
  // RFC 4648 section 10.
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) {
    EXPECT_EQ(common::Base64(in), out);
    EXPECT_EQ(common::DecodeBase64(out).value(), in);
  }
  std::mt19937 rng(7);
  std::string bytes(1000, '\0');
  for (char& c : bytes) c = static_cast<char>(rng());
  EXPECT_EQ(common::DecodeBase64(common::Base64(bytes)).value(), bytes);
  std::size_t bad = 0;
  EXPECT_FALSE(common::DecodeBase64("Zm9v!A==", &bad));
  EXPECT_EQ(bad, 4u);
  EXPECT_FALSE(common::DecodeBase64("Zm9", &bad));
  EXPECT_FALSE(common::DecodeBase64("Zg=a", &bad));
}

}  // namespace
}  // namespace waco::foxglove
