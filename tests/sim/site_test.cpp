// The shipped hall site as the simulator loads it.

#include "waco/sim/site.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/fixtures.hpp"

namespace waco::sim {
namespace {

// The paper's lateral references: 1.7 m (A), 11.5 m (B), 4 m (C).
TEST(HallSite, ReproducesThePapersReferenceDistances) {
  const auto& site = test::HallSite();
  const auto dist = [&](const char* loc) {
    const auto& rp = site.reference_points.at(loc);
    const auto box = site.model.ComponentBounds(site.model.ComponentIndex(rp.lateral_reference));
    const double x = rp.point_m.x();
    return std::min(std::abs(x - box.min().x()), std::abs(x - box.max().x()));
  };
  EXPECT_NEAR(dist("A"), 1.7, 1e-9);
  EXPECT_NEAR(dist("B"), 11.5, 1e-9);
  EXPECT_NEAR(dist("C"), 4.0, 1e-9);
}

// The two-storey IFC house: materials by name, pattern and kind; door states.
TEST(HouseSite, MaterialsByNamePatternAndKind) {
  const Site site = LoadSite(test::SourcePath("scenes/house/site.yaml"));
  EXPECT_EQ(site.MaterialOf("Duschwand"), "glass");          // by name (a plate: no kind entry)
  EXPECT_EQ(site.MaterialOf("Außenwand Süd"), "brick");      // by the pattern "Außenwand*"
  EXPECT_EQ(site.MaterialOf("Innenwand Küche"), "plaster");  // the default
  EXPECT_EQ(site.MaterialOf("Fenster Küche"), "glass");      // by kind: window
  EXPECT_EQ(site.MaterialOf("Tür Küche"), "wood");           // by kind: door
  const int wall = site.model.ComponentIndex("Innenwand Küche");
  EXPECT_EQ(site.MaterialOf(site.model.components()[wall].global_id), "plaster");
}

TEST(HouseSite, DoorStatesFromTheSiteAndOverrides) {
  const Site site = LoadSite(test::SourcePath("scenes/house/site.yaml"));
  EXPECT_EQ(DoorComponents(site.model).size(), 2u);
  EXPECT_EQ(site.DoorStateOf("Tür Küche"), DoorState::kOpen);   // door_default: open
  EXPECT_EQ(site.DoorStateOf("Tür Bad"), DoorState::kClosed);
  EXPECT_EQ(OpenDoors(site, {}), std::vector<std::string>{"Tür Küche"});
  EXPECT_TRUE(OpenDoors(site, {{"Tür Küche", DoorState::kClosed}}).empty());
  const std::string bad_guid = site.model.components()[site.model.ComponentIndex("Tür Bad")].global_id;
  EXPECT_EQ(OpenDoors(site, {{bad_guid, DoorState::kOpen}}).size(), 2u);   // by GlobalId
  try {
    OpenDoors(site, {{"Innenwand Küche", DoorState::kOpen}});
    ADD_FAILURE() << "a wall is no door";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'Innenwand Küche' is no door"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'Tür Bad'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::sim
