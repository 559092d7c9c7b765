#include "registry.hpp"

#include <stdexcept>

#include "protocol.hpp"

namespace waco::rosbridge {

void Registry::Declare(const std::string& name, const std::string& type, Direction dir) {
  if (name.empty()) throw std::invalid_argument("rosbridge: empty topic or service name");
  std::lock_guard<std::mutex> lock(mu_);
  auto& table = dir == Direction::kService ? services_ : topics_;
  auto it = table.find(name);
  if (it == table.end()) {
    table.emplace(name, Declaration{type, dir});
    return;
  }
  if (it->second.direction != dir)
    throw std::invalid_argument("rosbridge: topic '" + name + "' is already declared in the other direction");
  if (it->second.type != type)
    throw std::invalid_argument("rosbridge: '" + name + "' is declared with type '" + it->second.type + "', not '" +
                                type + "'");
}

Declaration Registry::Lookup(const std::string& name, Direction dir, const std::string& client_type) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto& table = dir == Direction::kService ? services_ : topics_;
  auto it = table.find(name);
  if (it == table.end() || it->second.direction != dir) {
    std::string what = dir == Direction::kService ? "service" : "topic";
    std::string msg = "unknown " + what + " '" + name + "'";
    if (it != table.end() && dir == Direction::kRobotPublishes)
      msg += " (it is published by clients, not by the robot)";
    else if (it != table.end())
      msg += " (it is published by the robot; clients cannot publish it)";
    msg += dir == Direction::kService           ? "; services:"
           : dir == Direction::kRobotPublishes ? "; the robot publishes:"
                                                : "; the robot accepts:";
    for (const auto& [n, d] : table)
      if (d.direction == dir) msg += " " + n;
    throw protocol::ProtocolError(msg);
  }
  if (!client_type.empty() && client_type != it->second.type)
    throw protocol::ProtocolError("type mismatch on '" + name + "': the robot declares '" + it->second.type +
                                  "', got '" + client_type + "'");
  return it->second;
}

}  // namespace waco::rosbridge
