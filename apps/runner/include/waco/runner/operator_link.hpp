#pragma once
// OperatorLink: a mission's live operator interface, the rosbridge v2 endpoint
// of stack/rosbridge wired to the manager (paper Sec. III-A: the COMPAS /
// roslibpy front end). Once per manager step, on the lockstep thread:
//   - queued requests are drained in arrival order: /waco/pause, resume, skip,
//     abort (services, or words on /waco/operator_command) act on the manager
//     at the current simulation time; /waco/submit_task turns its `task`
//     object into a task_interface::TaskSpec (each field's JSON type checked
//     against the TaskSpec member, then the YAML loader's checks: an unknown
//     field, a wrong type or a non-finite number is refused with the field
//     named, and nothing changes),
//     resolves it against the building model (a task off the wall is refused
//     with the reason) and appends it to the manager's list, which runs it
//     after the tasks before it (also after all were handled);
//   - /waco/robot_state is published every `state_period_s` of simulation
//     time (the estimate, building frame), /waco/task_status whenever a task's
//     status changes and every `status_period_s`.
// The simulation stays lockstep; what an operator sends takes effect at the
// next manager step after it arrives, so a run with an operator is reproducible
// only as far as the operator's timing is. `pace_real_time_factor` > 0 holds
// the simulation to at most that many times real time, so that a person can
// follow it (0: as fast as it goes).
//
// Scenario section:
//   operator_link: {server: {host, port, allowed_origins, token_file, ...},
//                   state_period_s, status_period_s, pace_real_time_factor}
// (server: rosbridge::ServerParams; a non-loopback host without token_file is a
// ConfigError naming operator_link.server.token_file at load).

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "waco/manager/manager.hpp"
#include "waco/rosbridge/operator_api.hpp"
#include "waco/rosbridge/server.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/sim/site.hpp"
#include "waco/task_interface/tasks.hpp"

namespace waco::runner {

struct OperatorLinkParams {
  rosbridge::ServerParams server;        // host, port, ... of the websocket endpoint
  double state_period_s = 0.1;           // s, simulated; /waco/robot_state period
  double status_period_s = 1.0;          // s, simulated; /waco/task_status period (and on every change)
  double pace_real_time_factor = 0.0;    // at most this many times real time; 0: as fast as it goes
  template <class V>
  void VisitFields(V& v) {
    v("server", server);
    v("state_period_s", state_period_s);
    v("status_period_s", status_period_s);
    v("pace_real_time_factor", pace_real_time_factor);
  }
  void Validate() const;
};

// The manager's task for a resolved building task (its dots, the HAL flag, labels).
manager::ManagedTask ManagedTaskFromResolved(const task_interface::ResolvedTask& r);

// A submit_task `task` object as a TaskSpec. Throws common::ConfigError naming
// the field: a JSON value of the wrong type (the string "1.5" for a number,
// "true" for a boolean), then the same checks as a scenario's `tasks:` entry
// (unknown fields, non-finite numbers, unknown type or tool, ranges).
task_interface::TaskSpec TaskSpecFromJson(const nlohmann::json& task);

class OperatorLink final : public Component {
 public:
  // Binds the endpoint (throws std::runtime_error when the port is taken). The
  // manager and the task interface must outlive the link; `estimate` gives the
  // pose published as robot_state (the manager's own source). A submitted task
  // that names a `location` gets that reference point's component, position and
  // lateral reference where it names none, as a scenario's tasks do.
  OperatorLink(const OperatorLinkParams& params, manager::Manager& manager,
               const task_interface::TaskInterface& tasks, manager::EstimateSource estimate,
               std::map<std::string, sim::ReferencePoint> locations);
  ~OperatorLink() override;
  void Tick(double t_s) override;

  int port() const { return server_->port(); }
  // {port, requests, commands, tasks_submitted, tasks_rejected, connections,
  //  published, errors, refused_handshakes, auth_refusals, rate_limited}
  nlohmann::json Stats() const;

 private:
  rosbridge::ServiceReply Handle(const rosbridge::Request& r, double t);

  OperatorLinkParams params_;
  manager::Manager& manager_;
  const task_interface::TaskInterface& tasks_;
  manager::EstimateSource estimate_;
  std::map<std::string, sim::ReferencePoint> locations_;
  std::unique_ptr<rosbridge::Server> server_;
  double next_state_t_ = 0.0, next_status_t_ = 0.0;
  std::vector<rosbridge::operator_api::TaskStatus> last_status_;   // as last published
  std::uint64_t requests_ = 0, commands_ = 0, submitted_ = 0, rejected_ = 0;
  std::chrono::steady_clock::time_point wall0_;
  double t0_ = -1.0;
};

}  // namespace waco::runner
