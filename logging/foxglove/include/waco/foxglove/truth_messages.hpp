#pragma once
// Ground truth as messages of a run's log, on topics of its own (/truth/...,
// docs/logs.md): what the simulator knows and the stack never sees.
//
//   waco.GroundTruth          the true base and end-effector poses, the base's
//                             velocities, the arm's joints, the marker's spring
//   waco.AsBuiltDeviations    how the as-built world differs from the model
//   foxglove.SceneUpdate      the dots the marker left (spheres, EncodeDots)
//
// The logging layer does not see the simulator: the runner fills these plain
// structs from it. Frames: "map" (the building frame); SI units; robot-clock
// seconds. Pure functions: any thread.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "waco/common/geometry.hpp"
#include "waco/foxglove/json_schema.hpp"

namespace waco::foxglove {

struct TruthSample {
  double t_s = 0.0;
  common::Rigidd T_building_base, T_building_ee;
  Eigen::Vector3d v_building_base_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_building_base_radps = Eigen::Vector3d::Zero();
  std::vector<double> arm_q_rad;        // j1..j6
  double marker_compression_m = 0.0;
};
std::string EncodeGroundTruth(const TruthSample& g);
std::string GroundTruthSchema();

// One component's deviation (sim::ComponentDeviation's recorded fields).
struct AsBuiltDeviation {
  std::string component;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();       // building frame
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   // roll, pitch, yaw about the pivot
  std::vector<double> pivot_m;                              // empty: the component's centroid
  std::string material;                                     // empty: as planned
  bool removed = false;
  double feather_m = 0.0;
};
// `objects`: names of the objects the model lacks (static obstacles, people).
std::string EncodeAsBuiltDeviations(double t_s, const std::vector<AsBuiltDeviation>& deviations,
                                    const std::vector<std::string>& objects);
std::string AsBuiltDeviationsSchema();

// The dots so far as one entity "dots" (frame "map") of spheres `diameter_m` wide.
std::string EncodeDots(double t_s, const std::vector<Eigen::Vector3d>& dots_building_m, double diameter_m);

}  // namespace waco::foxglove
