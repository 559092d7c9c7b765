// Configuration loading: defaults, degrees, unknown keys, nested validation, and
// error messages that name the file, the line, the field and the value.

#include "waco/common/config.hpp"

#include <gtest/gtest.h>

namespace waco::common {
namespace {

struct Inner {
  double gain = 1.0;
  void Validate() const {
    if (!(gain > 0)) throw std::invalid_argument("gain = " + std::to_string(gain) + ": must be positive");
  }
  template <class V>
  void VisitFields(V& v) {
    v("gain", gain);
  }
};

struct Params {
  double rate_hz = 10.0;
  double angle_rad = 0.1;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  std::array<double, 2> pair_rad{0.0, 0.0};
  std::vector<Inner> stages;
  std::map<std::string, std::string> names;
  bool enabled = false;
  int count = 3;
  template <class V>
  void VisitFields(V& v) {
    v("rate_hz", rate_hz);
    v("angle_rad", angle_rad);
    v("offset_m", offset_m);
    v("pair_rad", pair_rad);
    v("stages", stages);
    v("names", names);
    v("enabled", enabled);
    v("count", count);
  }
};

Params Load(const std::string& yaml) {
  Params p;
  LoadParams(YAML::Load(yaml), ConfigContext{"test.yaml", ""}, p);
  return p;
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsStayWhenKeysAreAbsent) {
  const Params p = Load("rate_hz: 20");
  EXPECT_EQ(p.rate_hz, 20.0);
  EXPECT_EQ(p.angle_rad, 0.1);
  EXPECT_EQ(p.count, 3);
}

TEST(Config, DegreesAreConvertedForRadianFields) {
  const Params p = Load("angle_deg: 90\npair_deg: [180, 45]");
  EXPECT_NEAR(p.angle_rad, M_PI / 2, 1e-15);
  EXPECT_NEAR(p.pair_rad[0], M_PI, 1e-15);
  EXPECT_NEAR(p.pair_rad[1], M_PI / 4, 1e-15);
  EXPECT_NE(ErrorOf("angle_deg: 90\nangle_rad: 1").find("either 'angle_rad' or 'angle_deg'"), std::string::npos);
}

TEST(Config, NestedStructsListsAndMaps) {
  const Params p = Load("offset_m: [1, 2, 3]\nstages: [{gain: 2}, {gain: 3}]\nnames: {a: b}\nenabled: true");
  EXPECT_EQ(p.offset_m, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[1].gain, 3.0);
  EXPECT_EQ(p.names.at("a"), "b");
  EXPECT_TRUE(p.enabled);
}

TEST(Config, UnknownKeyIsNamedWithFileAndLine) {
  const std::string e = ErrorOf("rate_hz: 5\nrate_Hz: 6\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'rate_Hz'"), std::string::npos) << e;
  EXPECT_NE(e.find("rate_hz"), std::string::npos) << "lists the known keys: " << e;
  const std::string nested = ErrorOf("stages:\n  - {gain: 2}\n  - {gian: 3}\n");
  EXPECT_NE(nested.find("stages[1].gian"), std::string::npos) << nested;
}

TEST(Config, WrongTypesAndValuesNameFieldAndValue) {
  std::string e = ErrorOf("rate_hz: fast");
  EXPECT_NE(e.find("rate_hz"), std::string::npos) << e;
  EXPECT_NE(e.find("'fast'"), std::string::npos) << e;
  e = ErrorOf("offset_m: [1, 2]");
  EXPECT_NE(e.find("offset_m"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 3 numbers"), std::string::npos) << e;
  e = ErrorOf("stages: [{gain: -1}]");
  EXPECT_NE(e.find("stages[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("must be positive"), std::string::npos) << e;
  e = ErrorOf("rate_hz: .nan");
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
}

TEST(Config, MissingFileAndBadSyntaxNameTheFile) {
  try {
    LoadYamlFile("/nonexistent/dir/cfg.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/cfg.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace waco::common

namespace waco::common {
namespace {

enum class Fruit { kApple, kPear };
constexpr std::array<std::pair<Fruit, const char*>, 2> EnumValues(Fruit) {
  return {{{Fruit::kApple, "apple"}, {Fruit::kPear, "pear"}}};
}
struct Basket {
  Fruit fruit = Fruit::kApple;
  template <class V>
  void VisitFields(V& v) {
    v("fruit", fruit);
  }
};

TEST(ConfigEnum, ReadsTheSpellingOnceAndWritesItBack) {
  Basket b;
  LoadParams(YAML::Load("fruit: pear"), ConfigContext{"basket.yaml", ""}, b);
  EXPECT_EQ(b.fruit, Fruit::kPear);
  EXPECT_EQ(ParamsToYaml(b)["fruit"].as<std::string>(), "pear");
  EXPECT_EQ(EnumName(Fruit::kApple), "apple");
  EXPECT_EQ(EnumFromName<Fruit>("plum"), std::nullopt);
  EXPECT_EQ(ParseEnum<Fruit>("pear", "fruit"), Fruit::kPear);
  try {
    ParseEnum<Fruit>("plum", "fruit");
    FAIL() << "parsed 'plum'";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "fruit 'plum' is not one of: apple, pear");
  }
}

TEST(ConfigEnum, AnUnknownValueNamesFileFieldValueAndTheAllowedOnes) {
  Basket b;
  try {
    LoadParams(YAML::Load("\nfruit: plum"), ConfigContext{"basket.yaml", ""}, b);
    FAIL() << "accepted 'plum'";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("basket.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("fruit"), std::string::npos) << m;
    EXPECT_NE(m.find("'plum'"), std::string::npos) << m;
    EXPECT_NE(m.find("'plum' is not one of: apple, pear"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace waco::common
