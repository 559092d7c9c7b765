#pragma once
// Off-screen rendering of a MuJoCo scene with OSMesa (software GL: no display,
// no GPU), and PNG output.
//
// One OffscreenRenderer owns one OSMesa context and MuJoCo render context for one
// model; it renders from any mjData of that model. It fails loudly: a context that
// cannot be made, an off-screen buffer that is not current, or a frame without
// contrast (a blank buffer) throws std::runtime_error instead of writing an empty
// picture.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace waco::render {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb;   // row-major, top row first
};

// An orbit camera: looks at `lookat` from `distance_m`, azimuth about z and
// elevation (negative looks down), radians.
struct CameraView {
  Eigen::Vector3d lookat = Eigen::Vector3d::Zero();
  double distance_m = 5.0;
  double azimuth_rad = 0.0;
  double elevation_rad = -0.5;
  // Geoms of the static world whose lowest point lies above this height (m)
  // are not drawn: the storeys above the robot cut away. +inf draws all.
  double cut_above_z_m = std::numeric_limits<double>::infinity();
};

// A decoration drawn on top of the model (marker dots, targets, paths).
struct Decoration {
  enum class Shape { kSphere, kDisc, kBox };
  Shape shape = Shape::kSphere;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // disc axis
  Eigen::Vector3d size_m{0.01, 0.01, 0.01};           // sphere: radius; disc: radius, -, half thickness
  Eigen::Vector4f rgba{1.f, 0.f, 0.f, 1.f};
};

class OffscreenRenderer {
 public:
  // width/height must not exceed the model's <visual><global offwidth/offheight>.
  OffscreenRenderer(const mjModel* model, int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders the state in `data` (kinematics must be current: mj_forward or a step).
  Image Render(mjData* data, const CameraView& view, const std::vector<Decoration>& extra = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Standard deviation of the luminance (0..255): a blank frame is ~0.
double LuminanceStdDev(const Image& image);

// Writes an RGB PNG atomically; throws std::runtime_error naming the path.
void WritePng(const Image& image, const std::string& path);

}  // namespace waco::render
