#include "waco/foxglove/stack_messages.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "waco/foxglove/frames.hpp"
#include "waco/foxglove/scene.hpp"

namespace waco::foxglove {

namespace {

// A matrix, row major, as a flat array of numbers.
template <class M>
Json RowMajor(const M& m) {
  Json a = Json::array();
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) a.push_back(NumberJson(m(r, c)));
  return a;
}

// The header fields every waco message starts with.
Json Stamped(double t_s) { return {{"timestamp", TimeJson(t_s)}, {"t_s", NumberJson(t_s)}}; }

// The header fields' schemas, then `more`.
Json StampedSchema(std::string_view title, std::string_view description,
                   std::initializer_list<std::pair<std::string_view, Json>> more) {
  Json s = ObjectSchema(title, description, more);
  s["properties"]["timestamp"] = TimeSchema("The message's time on the robot clock (as t_s)");
  s["properties"]["t_s"] = NumberSchema("Robot-clock time (s)");
  s["required"].push_back("timestamp");
  s["required"].push_back("t_s");
  return s;
}

// A count (iterations, points, beams): a non-negative int.
Json CountSchema() { return IntegerSchema("", 0, std::uint64_t(std::numeric_limits<int>::max())); }

constexpr std::size_t kCovarianceEntries6 = 36;
constexpr std::size_t kCovarianceEntries3 = 9;
constexpr std::size_t kEstimateBytes = 2048;   // a message's size, reserved up front

}  // namespace

std::string EncodeEstimate(const estimation::BaseEstimate& e) {
  JsonWriter w(kEstimateBytes);
  w.BeginObject().Key("timestamp");
  WriteTime(w, e.t_s);
  w.Key("t_s").Number(e.t_s).Key("frame_id").String(kMapFrame).Key("pose");
  WritePose(w, e.T_building_base);
  w.Key("yaw_rad").Number(std::atan2(e.T_building_base.R(1, 0), e.T_building_base.R(0, 0)));
  w.Key("velocity_mps");
  WriteVec3Array(w, e.v_building_mps);
  w.Key("angular_velocity_radps");
  WriteVec3Array(w, e.omega_base_radps);
  w.Key("covariance").BeginArray();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) w.Number(e.covariance(r, c));
  w.EndArray().Key("sigma_position_m");
  WriteVec3Array(w, e.covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt());
  w.Key("sigma_rotation_rad");
  WriteVec3Array(w, e.covariance.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt());
  w.Key("health").String(estimation::ToString(e.health)).Key("health_reason").String(e.health_reason);
  w.EndObject();
  return std::move(w.text());
}

std::string EstimateSchema() {
  return SchemaText(StampedSchema(
      "waco.Estimate", "The estimator's base estimate (base_link in map, the building frame)",
      {{"frame_id", StringSchema("Frame of the pose: map")},
       {"pose", PoseSchema("T_map_base_link (m)")},
       {"yaw_rad", NumberSchema("Heading of base_link about z (rad)")},
       {"velocity_mps", Vec3ArraySchema("Base velocity in map (m/s)")},
       {"angular_velocity_radps", Vec3ArraySchema("Base angular velocity in base_link (rad/s)")},
       {"covariance", FixedArraySchema(NumberSchema(""), kCovarianceEntries6,
                                       "6x6 covariance of [position (m), rotation (rad)] of the newest keyframe, "
                                       "row major")},
       {"sigma_position_m", Vec3ArraySchema("Square roots of the position variances (m)")},
       {"sigma_rotation_rad", Vec3ArraySchema("Square roots of the rotation variances (rad)")},
       {"health", EnumSchema({"ok", "degraded", "lost"}, "The estimate's health")},
       {"health_reason", StringSchema("Why it is not ok (empty when ok)")}}));
}

std::string EncodeIcpResult(const estimation::IcpReport& r) {
  const auto& res = r.result;
  // The correction: the aligned pose relative to the prediction (lidar frame).
  const common::Rigidd d = r.T_building_lidar_guess.Inverse() * res.T_building_lidar;
  const Eigen::AngleAxisd aa(d.R);
  Json m = Stamped(r.t_s);
  m["t_scan_s"] = NumberJson(r.t_scan_s);
  m["status"] = localization::ToString(res.status);
  m["converged"] = res.status == localization::IcpStatus::kConverged;
  m["usable"] = localization::Usable(res.status);
  m["applied"] = r.applied;
  m["iterations"] = res.iterations;
  m["points"] = res.points;
  m["inliers"] = res.inliers;
  m["fitness"] = NumberJson(res.points > 0 ? double(res.inliers) / res.points : 0.0);
  m["rms_residual_m"] = NumberJson(res.rms_residual_m);
  m["min_translation_constraint"] = NumberJson(res.min_translation_constraint);
  m["frame_id"] = kMapFrame;
  m["pose"] = PoseJson(res.T_building_lidar);
  m["correction_translation_m"] = Vec3ArrayJson(d.p);
  m["correction_rotation_rad"] = NumberJson(aa.angle());
  m["covariance"] = RowMajor(res.covariance);
  return MessageText(m);
}

std::string IcpResultSchema() {
  return SchemaText(StampedSchema(
      "waco.IcpResult", "One LiDAR sweep's ICP against the model map, as the estimator handled it (at t_s)",
      {{"t_scan_s", NumberSchema("The sweep's reference time: its first firing (s)")},
       {"status", EnumSchema({"converged", "max_iterations", "too_few_points", "too_few_inliers", "degenerate",
                              "diverged"},
                             "The matcher's status")},
       {"converged", BooleanSchema("status is converged")},
       {"usable", BooleanSchema("converged or max_iterations: offered to the estimator")},
       {"applied", BooleanSchema("The estimator fused it (not rejected by its gate)")},
       {"iterations", CountSchema()},
       {"points", CountSchema()},
       {"inliers", CountSchema()},
       {"fitness", NumberSchema("inliers / points")},
       {"rms_residual_m", NumberSchema("RMS point-to-plane residual of the inliers (m)")},
       {"min_translation_constraint", NumberSchema("Weakest translation direction's information")},
       {"frame_id", StringSchema("Frame of the pose: map")},
       {"pose", PoseSchema("T_map_lidar after alignment")},
       {"correction_translation_m", Vec3ArraySchema("The aligned lidar pose in the predicted one: translation (m)")},
       {"correction_rotation_rad", NumberSchema("... and rotation angle (rad)")},
       {"covariance", FixedArraySchema(NumberSchema(""), kCovarianceEntries6, "6x6 covariance, row major")}}));
}

std::string EncodeHalResult(double t_s, const std::string& task, const fine_localization::HalResult& h) {
  Json m = Stamped(t_s);
  m["task"] = task;
  m["status"] = fine_localization::ToString(h.status);
  m["frame_id"] = kMapFrame;
  m["pose"] = PoseJson(h.T_building_base);
  m["correction_m"] = Vec3ArrayJson(h.correction_m);
  m["covariance"] = RowMajor(h.covariance);
  m["min_information"] = NumberJson(h.min_information);
  m["weakest_direction"] = Vec3ArrayJson(h.weakest_direction);
  m["beams"] = h.beams.size();
  m["surfaces"] = h.surfaces.size();
  m["used_prior"] = h.used_prior;
  m["prior_rejected"] = h.prior_rejected;
  m["plane_iterations"] = h.plane_iterations;
  m["message"] = h.message;
  return MessageText(m);
}

std::string HalResultSchema() {
  return SchemaText(StampedSchema(
      "waco.HalResult", "A high-accuracy localization (HAL) of the stopped base from its laser beams",
      {{"task", StringSchema("The task or station it ran for")},
       {"status", EnumSchema({"converged", "unconstrained", "too_few_beams", "no_convergence", "diverged"},
                             "The solver's status")},
       {"frame_id", StringSchema("Frame of the pose: map")},
       {"pose", PoseSchema("The corrected T_map_base_link (position corrected)")},
       {"correction_m", Vec3ArraySchema("Corrected minus initial base position (m)")},
       {"covariance", FixedArraySchema(NumberSchema(""), kCovarianceEntries3,
                                       "3x3 covariance of the position (m^2), row major")},
       {"min_information", NumberSchema("The weakest direction's information, in beams facing it squarely")},
       {"weakest_direction", Vec3ArraySchema("The weakest direction (unit, map)")},
       {"beams", CountSchema()},
       {"surfaces", CountSchema()},
       {"used_prior", BooleanSchema("The result fuses the estimator's position")},
       {"prior_rejected", BooleanSchema("A prior was given but disagreed with the beams")},
       {"plane_iterations", CountSchema()},
       {"message", StringSchema("The solver's note")}}));
}

std::string EncodeTaskEvent(const TaskEvent& e) {
  Json m = Stamped(e.t_s);
  m["task"] = e.task;
  m["type"] = e.type;
  m["status"] = e.status;
  m["reason"] = e.reason;
  m["location"] = e.location;
  m["group"] = e.group;
  return MessageText(m);
}

std::string TaskEventSchema() {
  return SchemaText(StampedSchema(
      "waco.TaskEvent", "A task changed state, or the manager logged an event (status \"event\")",
      {{"task", StringSchema("Task id (empty: a manager event without a task)")},
       {"type", StringSchema("navigate, reach or mark (empty for a manager event)")},
       {"status", EnumSchema({"pending", "active", "done", "failed", "skipped", "event"}, "The new state")},
       {"reason", StringSchema("Why it failed or was skipped; a manager event's text")},
       {"location", StringSchema("The task's location label")},
       {"group", StringSchema("The task's group label")}}));
}

std::string EncodeLog(double t_s, LogLevel level, const std::string& name, const std::string& message) {
  return MessageText({{"timestamp", TimeJson(t_s)},
                      {"level", static_cast<int>(level)},
                      {"message", message},
                      {"name", name},
                      {"file", ""},
                      {"line", 0}});
}

std::string LogSchema() {
  Json level = {{"description", "Log level: 0 UNKNOWN, 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL"},
                {"type", "integer"}, {"minimum", 0}, {"maximum", static_cast<int>(LogLevel::kFatal)}};
  return SchemaText(ObjectSchema("foxglove.Log", "A log message",
                                 {{"timestamp", TimeSchema("Timestamp of log message")},
                                  {"level", level},
                                  {"message", StringSchema("Log message")},
                                  {"name", StringSchema("Process or node name")},
                                  {"file", StringSchema("Filename")},
                                  {"line", IntegerSchema("Line number in the file", 0,
                                                         std::numeric_limits<std::uint32_t>::max())}}));
}

std::string EncodeTaskEventLog(const TaskEvent& e) {
  if (e.task.empty()) return EncodeLog(e.t_s, LogLevel::kInfo, "manager", e.reason);
  std::string text = "task " + e.task + (e.type.empty() ? "" : " (" + e.type + ")") + ": " + e.status;
  if (!e.reason.empty()) text += ": " + e.reason;
  return EncodeLog(e.t_s, e.status == "failed" ? LogLevel::kWarning : LogLevel::kInfo, "manager", text);
}

void MapSceneParams::Validate() const {
  if (!(cell_height_m > 0.0) || !std::isfinite(cell_height_m))
    throw std::invalid_argument("MapSceneParams.cell_height_m = " + std::to_string(cell_height_m) +
                                ": must be a positive number of metres");
  for (double c : rgba)
    if (!(c >= 0.0 && c <= 1.0))
      throw std::invalid_argument("MapSceneParams.rgba: " + std::to_string(c) + " is not within 0..1");
}

std::string EncodeObstacleGrid(double t_s, const planning::ObstacleGrid& grid, const MapSceneParams& p,
                               std::size_t* cubes) {
  p.Validate();
  const double res = grid.resolution_m();
  std::size_t n = 0;
  const auto write_cubes = [&](JsonWriter& w) {
    for (int iy = 0; iy < grid.ny(); ++iy) {
      const std::uint8_t* row = grid.row(iy);
      for (int ix = 0; ix < grid.nx();) {
        if (!row[ix]) {
          ++ix;
          continue;
        }
        const int from = ix;
        while (ix < grid.nx() && row[ix]) ++ix;
        const double x0 = grid.origin_m().x() + from * res, x1 = grid.origin_m().x() + ix * res;
        const double y = grid.origin_m().y() + (iy + 0.5) * res;
        WriteSized(w, PlanarPose(0.5 * (x0 + x1), y, 0.0, 0.5 * p.cell_height_m),
                   Eigen::Vector3d(x1 - x0, res, p.cell_height_m), p.rgba);
        ++n;
      }
    }
  };
  SceneEntity e;
  e.t_s = t_s;
  e.id = "occupancy";
  e.frame_id = kMapFrame;
  e.metadata = {{"resolution_m", std::to_string(res)}, {"cells", std::to_string(grid.CountOccupied())}};
  std::string text = EncodeSceneUpdate(e, {{"cubes", write_cubes}});
  if (cubes) *cubes = n;
  return text;
}

std::string EncodePlanarPath(double t_s, const std::vector<planning::Pose2>& poses, double z_m) {
  std::vector<common::Rigidd> list;
  list.reserve(poses.size());
  for (const auto& q : poses) list.push_back(PlanarPose(q.x_m, q.y_m, q.yaw_rad, z_m));
  return EncodePosesInFrame(t_s, kMapFrame, list);
}

}  // namespace waco::foxglove
