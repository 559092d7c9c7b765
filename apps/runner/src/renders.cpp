#include "waco/runner/renders.hpp"

#include <cmath>
#include <limits>

namespace waco::runner {

namespace {
// MuJoCo's default vertical field of view (deg 45): half-height per metre of distance.
constexpr double kHalfFovTan = 0.41421356;
constexpr double kMinCloseupM = 1.0;         // closest a robot view comes
constexpr double kWallClearanceM = 0.2;      // camera kept this far in front of a wall
}  // namespace

double Renders::CutAboveZ() const {
  if (s_.working_storey < 0) return std::numeric_limits<double>::infinity();
  const double z = s_.site.model.storeys()[s_.working_storey].elevation_m + s_.stack.storey_band.above_m;
  const common::BuildingModel& m = s_.site.model;
  for (std::size_t c = 0; c < m.components().size(); ++c)
    if (m.ComponentBounds(static_cast<int>(c)).min().z() > z) return z;
  return std::numeric_limits<double>::infinity();
}

render::CameraView Renders::KeepInView(render::CameraView v) const {
  v.cut_above_z_m = CutAboveZ();
  auto free_distance = [&](double azimuth) {
    const Eigen::Vector3d forward(std::cos(v.elevation_rad) * std::cos(azimuth),
                                  std::cos(v.elevation_rad) * std::sin(azimuth), std::sin(v.elevation_rad));
    const auto hit = sim_.world().Cast(v.lookat, -forward, sim_.Now(), 0.0, v.distance_m, false);
    if (!hit || !hit->hit) return v.distance_m;
    const Eigen::Vector3d at = v.lookat - hit->range_m * forward;
    if (at.z() > v.cut_above_z_m) return v.distance_m;   // cut away: not in the picture
    return hit->range_m - kWallClearanceM;
  };
  double best_az = v.azimuth_rad, best = free_distance(v.azimuth_rad);
  for (double offset : {0.5, -0.5, 1.0, -1.0, 1.6, -1.6, M_PI}) {
    if (best >= v.distance_m) break;
    const double d = free_distance(v.azimuth_rad + offset);
    if (d > best + 1e-9) {
      best = d;
      best_az = v.azimuth_rad + offset;
    }
  }
  v.azimuth_rad = best_az;
  v.distance_m = std::max(kMinCloseupM, std::min(v.distance_m, best));
  return v;
}

void Renders::EndPictures(const sim::GroundTruth& g) {
  const double cut = CutAboveZ();
  const Eigen::AlignedBox3d b = s_.stack_model.Bounds();
  render::CameraView overview;
  overview.azimuth_rad = M_PI / 2;   // looking north: the building's +y is up in the picture
  overview.lookat = Eigen::Vector3d(b.center().x(), b.center().y(), 0.0);
  if (std::isfinite(cut)) {
    // A plan view of the working storey, the storeys above cut away.
    const double aspect = static_cast<double>(s_.render.width) / s_.render.height;
    const Eigen::Vector3d e = b.sizes();
    overview.lookat.z() = s_.site.model.storeys()[s_.working_storey].elevation_m;
    overview.elevation_rad = -1.5;
    overview.distance_m = 1.1 * std::max(e.y() / (2 * kHalfFovTan), e.x() / (2 * kHalfFovTan * aspect));
    overview.cut_above_z_m = cut;
  } else {
    overview.distance_m = 1.15 * (b.max() - b.min()).head<2>().norm();
    overview.elevation_rad = -1.05;
  }
  Shot("overview", overview, DotDecorations());
  render::CameraView robot_view;
  robot_view.lookat = g.T_building_base.translation() + Eigen::Vector3d(0, 0, 0.6);
  robot_view.distance_m = 3.0;
  robot_view.azimuth_rad = std::atan2(g.T_building_base.linear()(1, 0), g.T_building_base.linear()(0, 0)) + 0.8;
  robot_view.elevation_rad = -0.4;
  Shot("robot", KeepInView(robot_view), DotDecorations());
}

}  // namespace waco::runner
