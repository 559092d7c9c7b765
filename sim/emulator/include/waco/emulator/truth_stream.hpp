#pragma once
// The ground-truth channel of the device emulator: what only the runner's
// scoring may read (never the stack). One JSON object per line on a TCP stream
// from the emulator to the runner:
//
//   {"type":"truth","t_s":..., "base":[x,y,z,qw,qx,qy,qz], "ee":[...], "tip":[...],
//    "lidar":[...], "v":[vx,vy,vz], "w":[wx,wy,wz], "q":[6], "dq":[6], "tau":[6],
//    "wheel_q":[4], "wheel_dq":[4], "marker_m":..., "position_mode":true}
//   {"type":"dot","t_s":..., "p":[x,y,z], "component":"wall_west"}
//   {"type":"contact","t_s":..., "link":"...", "geom":"...", "penetration_m":...}
//   {"type":"clearance","body":"...", "min_m":...}   (when a body's minimum falls)
//   {"type":"warning","text":"..."}                  (a MuJoCo warning)
//   {"type":"end","t_s":..., "reason":"..."}         (the emulator stops)
//
// Times are simulated seconds (the emulator's clock, 0 at its Activate()); the
// reader maps them onto its robot clock. Poses are building-frame positions (m)
// and unit quaternions. Encode and decode are pure and share this file, since
// both ends are the twin's own scoring (no device protocol is involved).

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "waco/sim/sim_robot.hpp"

namespace waco::emulator {

std::string EncodeTruth(const sim::GroundTruth& g);
std::string EncodeDot(const sim::DotEvent& d);
std::string EncodeContact(const sim::ContactEvent& c);
std::string EncodeClearance(const std::string& body, double min_m);
std::string EncodeWarning(const std::string& text);
std::string EncodeEnd(double t_s, const std::string& reason);

// One decoded line. Throws std::invalid_argument naming the field on a line
// that is not one of the records above.
struct TruthRecord {
  enum class Type { kTruth, kDot, kContact, kClearance, kWarning, kEnd } type = Type::kTruth;
  sim::GroundTruth truth;
  sim::DotEvent dot;
  sim::ContactEvent contact;
  std::string body, text;
  double min_m = 0.0, t_s = 0.0;
};
TruthRecord DecodeTruthLine(const std::string& line);

}  // namespace waco::emulator
