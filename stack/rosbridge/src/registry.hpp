#pragma once
// The names the owner declared (private to waco_rosbridge): topics the robot
// publishes, topics clients publish to, services; each with its type.
// Thread-safe (the owner declares, the network thread looks up).

#include <map>
#include <mutex>
#include <string>

namespace waco::rosbridge {

enum class Direction { kRobotPublishes, kClientsPublish, kService };

struct Declaration {
  std::string type;
  Direction direction;
};

class Registry {
 public:
  // Re-declaring with the same type is a no-op; an empty name, another type or
  // the other direction throws std::invalid_argument.
  void Declare(const std::string& name, const std::string& type, Direction dir);
  // The declaration of `name` in `dir`; a protocol::ProtocolError naming what
  // is declared when there is none, or when `client_type` (if not empty)
  // differs from the declared type.
  Declaration Lookup(const std::string& name, Direction dir, const std::string& client_type) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Declaration> topics_;     // both directions
  std::map<std::string, Declaration> services_;
};

}  // namespace waco::rosbridge
