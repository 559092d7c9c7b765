#pragma once
// Generates the MuJoCo model (MJCF text) of Waco in its as-built world from the
// URDF robot model, the drive properties and the as-built world's convex pieces.
// The MJCF is generated, never hand-maintained, so it cannot drift from the URDF:
// one MuJoCo body per URDF link (same name, same frame), one joint per movable
// URDF joint (same name), a free joint `base_free` on the root link.
//
// Collision filtering: robot geoms (contype 2, conaffinity 1) collide with world
// geoms (contype 1, conaffinity 2) and not with each other; floor geoms (4, 8)
// touch only the wheels (10, 5).

#include <map>
#include <string>

#include "waco/sim/drives.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/sim/as_built.hpp"

namespace waco::sim {

struct PhysicsParams {
  double timestep_s = 0.002;                 // physics step (s), at most 2 ms
  int offscreen_width = 1280;                // off-screen render buffer (px)
  int offscreen_height = 960;
  double contact_timeconst_s = 0.02;         // solref time constant of wheel contacts (s)
  double contact_dampratio = 1.0;            // solref damping ratio of wheel contacts
  // MuJoCo's solimp (dmin, dmax, width in m) of wheel-floor contacts: a soft
  // start like a pneumatic tyre, against stick-slip chatter while the base
  // slides sideways in a turn (docs/robot_model.md).
  Eigen::Vector3d contact_solimp{0.3, 0.95, 0.001};
  std::string friction_cone = "elliptic";     // elliptic | pyramidal
  double impratio = 1.0;                      // friction-to-normal impedance ratio
  int noslip_iterations = 0;                  // MuJoCo's noslip solver iterations (0: off)
  // Robot-world geom pairs (other than wheels on the floor) report distances up to
  // this (m) as inactive contacts (MuJoCo margin = gap): ground truth of the
  // robot's clearance to the world. Off by default: MuJoCo 2.2 reports bogus
  // distances within a margin (docs/robot_model.md), so the mission runner
  // measures the base's clearance by ray casting instead.
  double clearance_probe_m = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("timestep_s", timestep_s);
    v("offscreen_width", offscreen_width);
    v("offscreen_height", offscreen_height);
    v("contact_timeconst_s", contact_timeconst_s);
    v("contact_dampratio", contact_dampratio);
    v("contact_solimp", contact_solimp);
    v("friction_cone", friction_cone);
    v("impratio", impratio);
    v("noslip_iterations", noslip_iterations);
    v("clearance_probe_m", clearance_probe_m);
  }
  void Validate() const;
};

// Start pose of the base on the floor: planar pose; z is found from the floor.
struct StartPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  // Kinova's home posture with j1 turned to face forward (deg: 103 163 43 265 257 288).
  std::array<double, 6> arm_q_rad{1.79768913, 2.84488668, 0.75049158, 4.62512252, 4.48549125, 5.02654825};
  // The floor is the first floor surface below this height (m, building z):
  // 1 m above the working storey's floor (LoadScenario sets it), not from YAML.
  double floor_search_z_m = 1.0;
  template <class V>
  void VisitFields(V& v) {
    v("x_m", x_m);
    v("y_m", y_m);
    v("yaw_rad", yaw_rad);
    v("arm_q_rad", arm_q_rad);
  }
};

struct MjcfModel {
  std::string xml;
  std::map<std::string, int> world_geom_piece;   // world geom name -> index into AsBuiltWorld::pieces()
};

MjcfModel BuildMjcf(const common::RobotModel& robot, const sim::DriveParams& drives, const AsBuiltWorld& world,
                    const PhysicsParams& physics);

// MJCF-safe identifier for an arbitrary component name.
std::string SanitizeName(const std::string& name);

}  // namespace waco::sim
