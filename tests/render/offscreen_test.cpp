// Off-screen rendering with OSMesa draws the scene (not a blank buffer) and
// writes a readable PNG.

#include "waco/render/offscreen.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>

#include "support/fixtures.hpp"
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

TEST(OffscreenRender, RefusesASizeBeyondTheModelBuffer) {
  sim::PhysicsParams p;
  p.offscreen_width = 64;
  p.offscreen_height = 64;
  sim::Physics physics(sim::BuildMjcf(test::Robot(), test::Drives(), *test::HallWorld(), p).xml);
  EXPECT_THROW(OffscreenRenderer(physics.model(), 320, 240), std::invalid_argument);
}

}  // namespace
}  // namespace waco::render
