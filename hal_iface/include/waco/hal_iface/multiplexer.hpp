#pragma once
// Multiplexer: lets several consumers share one RobotInterface. Each client is a
// RobotInterface of its own with its own read buffer: a Read by any client pulls
// from the robot once and copies what arrived to every client, so each sees every
// reading exactly once. Writes go straight through (unset fields leave the other
// clients' commands in force). Lifecycle calls are forwarded once.
//
// Used when, for example, a scripted driver moves the robot while the stack's
// estimator listens. Not thread-safe: clients run in one executor.

#include <memory>
#include <string>
#include <vector>

#include "waco/hal_iface/robot_interface.hpp"

namespace waco::hal {

class Multiplexer {
 public:
  explicit Multiplexer(RobotInterface& robot);
  ~Multiplexer();
  Multiplexer(const Multiplexer&) = delete;
  Multiplexer& operator=(const Multiplexer&) = delete;

  // A new client; valid as long as the Multiplexer.
  RobotInterface& NewClient(const std::string& name);

 private:
  class Client;
  friend class Client;
  Status Pull();
  RobotInterface& robot_;
  std::vector<std::unique_ptr<Client>> clients_;
  Readings scratch_;
};

}  // namespace waco::hal
