#pragma once
// Multiplexer: lets several consumers share one RobotInterface. Each client is a
// RobotInterface of its own with its own read buffer: a Read by any client pulls
// from the robot once and copies what arrived to every client, so each sees every
// reading exactly once. Writes go straight through (unset fields leave the other
// clients' commands in force). Lifecycle calls are forwarded once.
//
// A client names the streams it consumes and gets only those (the clock and
// device health always): a client that reads rarely, such as the station
// executor that exists only at stations, would otherwise hold every LiDAR
// sweep of the drive until its first Read. The last client takes the robot's
// readings by move, the others copy them.
//
// Used when, for example, a scripted driver moves the robot while the stack's
// estimator listens. Not thread-safe: clients run in one executor.

#include <memory>
#include <string>
#include <vector>

#include "waco/hal_iface/robot_interface.hpp"

namespace waco::hal {

// The reading streams of Readings, as a bit set.
enum class Streams : unsigned {
  kImu = 1u << 0,
  kWheelEncoders = 1u << 1,
  kLidar = 1u << 2,
  kLaserDistance = 1u << 3,
  kArm = 1u << 4,
  kAll = (1u << 5) - 1,
};
constexpr Streams operator|(Streams a, Streams b) {
  return static_cast<Streams>(static_cast<unsigned>(a) | static_cast<unsigned>(b));
}
constexpr bool Has(Streams set, Streams s) { return (static_cast<unsigned>(set) & static_cast<unsigned>(s)) != 0; }

class Multiplexer {
 public:
  explicit Multiplexer(RobotInterface& robot);
  ~Multiplexer();
  Multiplexer(const Multiplexer&) = delete;
  Multiplexer& operator=(const Multiplexer&) = delete;

  // A new client that receives `streams`; valid as long as the Multiplexer.
  RobotInterface& NewClient(const std::string& name, Streams streams = Streams::kAll);

 private:
  class Client;
  friend class Client;
  Status Pull();
  RobotInterface& robot_;
  std::vector<std::unique_ptr<Client>> clients_;
  Readings scratch_;
};

}  // namespace waco::hal
