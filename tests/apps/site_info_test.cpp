// `waco site info` on the shipped IFC house: every element listed with its own
// name, GlobalId and kind; storeys; doors with widths, states and host walls;
// warnings for thin parts and the door the robot does not fit through.

#include "waco/runner/site_info.hpp"

#include <gtest/gtest.h>

#include <set>

#include "support/paths.hpp"

namespace waco::runner {
namespace {

class HouseInfo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    site_ = new sim::Site(sim::LoadSite(test::SourcePath("scenes/house/site.yaml")));
    world_ = new sim::AsBuiltWorld(*site_, sim::AsBuiltSpec{}, 1);
    info_ = new nlohmann::json(SiteInfo(*site_, *world_));
  }
  static void TearDownTestSuite() {
    delete info_;
    delete world_;
    delete site_;
  }
  static sim::Site* site_;
  static sim::AsBuiltWorld* world_;
  static nlohmann::json* info_;
};
sim::Site* HouseInfo::site_ = nullptr;
sim::AsBuiltWorld* HouseInfo::world_ = nullptr;
nlohmann::json* HouseInfo::info_ = nullptr;

TEST_F(HouseInfo, EveryElementHasItsOwnNameGlobalIdAndKind) {
  const nlohmann::json& comps = (*info_)["components"];
  ASSERT_EQ(comps.size(), site_->model.components().size());
  std::set<std::string> ids, kinds;
  for (const auto& c : comps) {
    EXPECT_EQ(c["global_id"].get<std::string>().size(), 22u) << c.dump();
    EXPECT_NE(c["name"], c["global_id"]) << "unnamed: " << c.dump();
    EXPECT_NE(c["name"], "IfcMappedItem");
    EXPECT_FALSE(c["storey"].get<std::string>().empty()) << c.dump();
    EXPECT_GT(c["triangles"].get<int>(), 0);
    EXPECT_TRUE(c.contains("collision")) << c.dump();
    ids.insert(c["global_id"].get<std::string>());
    kinds.insert(c["kind"].get<std::string>());
  }
  EXPECT_EQ(ids.size(), comps.size());   // one component per product
  for (const char* k : {"floor", "wall", "door", "window", "roof", "stair", "railing", "furniture", "ceiling", "plate"})
    EXPECT_TRUE(kinds.count(k)) << k;
}

TEST_F(HouseInfo, StoreysDoorsAndWarnings) {
  const nlohmann::json& storeys = (*info_)["storeys"];
  ASSERT_EQ(storeys.size(), 2u);
  EXPECT_EQ(storeys[0]["name"], "Erdgeschoss");
  EXPECT_NEAR(storeys[1]["elevation_m"].get<double>(), 3.0, 1e-6);
  const nlohmann::json& doors = (*info_)["doors"];
  ASSERT_EQ(doors.size(), 2u);
  EXPECT_EQ(doors[0]["name"], "Tür Küche");
  EXPECT_NEAR(doors[0]["width_m"].get<double>(), 1.6, 1e-9);
  EXPECT_EQ(doors[0]["state"], "open");
  EXPECT_EQ(doors[0]["host_wall"], "Innenwand Küche");
  EXPECT_EQ(doors[1]["state"], "closed");
  std::string warnings;
  for (const auto& w : (*info_)["warnings"]) warnings += w.get<std::string>() + "\n";
  EXPECT_NE(warnings.find("Duschwand (" ), std::string::npos) << warnings;   // the zero-thickness shower panel
  EXPECT_NE(warnings.find("collided as a thin slab"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("door Tür Bad"), std::string::npos) << warnings;     // 0.8 m: the base cannot pass
  EXPECT_NE(SiteInfoText(*info_).find("Tür Küche"), std::string::npos);
}

TEST_F(HouseInfo, WallsWithOpeningsAreSplitAroundThem) {
  for (const auto& c : (*info_)["components"]) {
    if (c["name"] != "Innenwand Küche") continue;
    EXPECT_EQ(c["collision"].value("split", 0), 3) << c.dump();   // two jambs and the lintel
    return;
  }
  FAIL() << "no Innenwand Küche";
}

}  // namespace
}  // namespace waco::runner
