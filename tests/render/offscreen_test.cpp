// Off-screen rendering with OSMesa draws the scene (not a blank buffer) and
// writes a readable PNG.

#include "waco/render/offscreen.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <limits>

#include "support/fixtures.hpp"
#include "support/paths.hpp"
#include "waco/sim/site.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/physics.hpp"

namespace waco::render {
namespace {

TEST(OffscreenRender, DrawsTheHallAndTheRobot) {
  sim::Physics physics(sim::BuildMjcf(test::Robot(), test::Drives(), *test::HallWorld(), {}).xml);
  physics.ResetBase(6.0, 4.0, 0.0, 0.5, sim::StartPose{}.arm_q_rad);
  OffscreenRenderer renderer(physics.model(), 320, 240);
  CameraView robot;
  robot.lookat = {6.0, 4.0, 0.5};
  robot.distance_m = 3.0;
  robot.azimuth_rad = 0.8;
  robot.elevation_rad = -0.4;
  const Image a = renderer.Render(physics.data(), robot);
  EXPECT_EQ(a.width, 320);
  EXPECT_GT(LuminanceStdDev(a), 10.0);
  // Looking at the same spot with the robot moved away shows a different picture.
  physics.ResetBase(15.0, 12.0, 0.0, 0.5, sim::StartPose{}.arm_q_rad);
  const Image b = renderer.Render(physics.data(), robot);
  double diff = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) diff += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  EXPECT_GT(diff / a.rgb.size(), 2.0) << "the robot is not in the picture";

  const std::string path = testing::TempDir() + "/robot.png";
  WritePng(a, path);
  FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_TRUE(f);
  unsigned char sig[8];
  ASSERT_EQ(std::fread(sig, 1, 8, f), 8u);
  std::fclose(f);
  EXPECT_EQ(png_sig_cmp(sig, 0, 8), 0);
}

// The house from above: its roof hides the robot; cut above the ground floor's
// band, the robot under it is in the picture (and the robot itself is never cut).
TEST(OffscreenRender, CutsAwayTheStoreysAboveAHeight) {
  const sim::Site site = sim::LoadSite(test::SourcePath("scenes/house/site.yaml"));
  const sim::AsBuiltWorld world(site, sim::AsBuiltSpec{}, 1);
  sim::Physics physics(sim::BuildMjcf(test::Robot(), test::Drives(), world, {}).xml);
  CameraView plan;
  plan.lookat = {3.0, 3.0, 0.0};
  plan.distance_m = 4.0;
  plan.azimuth_rad = M_PI / 2;
  plan.elevation_rad = -1.5;
  OffscreenRenderer renderer(physics.model(), 160, 120);
  auto mean_diff = [](const Image& a, const Image& b) {
    double d = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) d += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
    return d / a.rgb.size();
  };
  physics.ResetBase(3.0, 3.0, 0.0, 0.0, sim::StartPose{}.arm_q_rad);
  const Image roof_here = renderer.Render(physics.data(), plan);
  plan.cut_above_z_m = 2.2;
  const Image cut_here = renderer.Render(physics.data(), plan);
  physics.ResetBase(9.0, 6.5, 0.0, 0.0, sim::StartPose{}.arm_q_rad);
  const Image cut_gone = renderer.Render(physics.data(), plan);
  plan.cut_above_z_m = std::numeric_limits<double>::infinity();
  const Image roof_gone = renderer.Render(physics.data(), plan);
  EXPECT_LT(mean_diff(roof_here, roof_gone), 0.5) << "under the roof the robot is not seen";
  EXPECT_GT(mean_diff(cut_here, cut_gone), 2.0) << "with the storeys above cut away it is";
  EXPECT_GT(mean_diff(roof_here, cut_here), 2.0);
}

TEST(OffscreenRender, RefusesASizeBeyondTheModelBuffer) {
  sim::PhysicsParams p;
  p.offscreen_width = 64;
  p.offscreen_height = 64;
  sim::Physics physics(sim::BuildMjcf(test::Robot(), test::Drives(), *test::HallWorld(), p).xml);
  EXPECT_THROW(OffscreenRenderer(physics.model(), 320, 240), std::invalid_argument);
}

}  // namespace
}  // namespace waco::render
