#pragma once
// The robot's operator vocabulary over rosbridge: the names, types and message
// layouts a roslibjs / roslibpy operator console uses. Everything is plain JSON
// (what rosbridge carries); the robot side converts it.
//
// Services (call_service; answered after the owner's control step):
//   /waco/pause, /waco/resume, /waco/skip, /waco/abort     std_srvs/Trigger
//       request {}          response {success: bool, message: string}
//   /waco/submit_task                                      waco_msgs/SubmitTask
//       request {task: {id, type, component, position_m: [x, y, z],
//                       lateral_reference, pattern: {rows, cols, spacing_m},
//                       tool, hal, location, group}}
//         (the fields of task_interface::TaskSpec, passed through unchecked;
//         a request field other than `task` is refused)
//       response {success: bool, message: string}
// Topics the robot publishes (subscribe):
//   /waco/robot_state    waco_msgs/RobotState
//       {pose: {x, y, yaw}, mode, t_s}   building frame; metres, radians;
//                                        t_s is simulation time in seconds
//   /waco/task_status    waco_msgs/TaskStatusArray
//       {tasks: [{id, state, reason}, ...]}
// Topic the robot accepts (publish):
//   /waco/operator_command   std_msgs/String   {data: "pause"|"resume"|"skip"|"abort"}
//       the same four commands as the services, without an answer

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "waco/rosbridge/server.hpp"

namespace waco::rosbridge::operator_api {

inline constexpr const char* kPauseService = "/waco/pause";
inline constexpr const char* kResumeService = "/waco/resume";
inline constexpr const char* kSkipService = "/waco/skip";
inline constexpr const char* kAbortService = "/waco/abort";
// Emergency stop: the base stops and the arm holds at once; the mission ends
// with status estop (a resume does not undo it).
inline constexpr const char* kEstopService = "/waco/estop";
inline constexpr const char* kTriggerType = "std_srvs/Trigger";
inline constexpr const char* kSubmitTaskService = "/waco/submit_task";
inline constexpr const char* kSubmitTaskType = "waco_msgs/SubmitTask";

inline constexpr const char* kRobotStateTopic = "/waco/robot_state";
inline constexpr const char* kRobotStateType = "waco_msgs/RobotState";
inline constexpr const char* kTaskStatusTopic = "/waco/task_status";
inline constexpr const char* kTaskStatusType = "waco_msgs/TaskStatusArray";
inline constexpr const char* kOperatorCommandTopic = "/waco/operator_command";
inline constexpr const char* kOperatorCommandType = "std_msgs/String";

// Declares all of the above on `server`.
void Declare(Server& server);

enum class Command { kPause, kResume, kSkip, kAbort, kEstop };
const char* CommandName(Command c);   // "pause", ...

// The command a request carries: a call of one of the five Trigger services, or
// an /waco/operator_command message whose data is one of the five words.
// nullopt for anything else (including an operator_command with another word).
std::optional<Command> ParseCommand(const Request& request);

// Whether `request` is a /waco/submit_task call.
bool IsSubmitTask(const Request& request);
// Its `task` object; nullopt, with *error set, when the request is not a
// submit_task call, `task` is missing or not an object, or the request has
// another field (answer with TriggerReply(false, *error)). The task's fields
// are not checked here.
std::optional<nlohmann::json> SubmitTaskArgs(const Request& request, std::string* error);

// {success, message}: the response of every service above (the call's rosbridge
// `result` is true either way; `success` says whether the robot did it).
ServiceReply TriggerReply(bool success, const std::string& message);

struct RobotState {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  std::string mode;      // e.g. "idle", "driving", "paused"
  double t_s = 0.0;      // simulation time
};
nlohmann::json ToJson(const RobotState& state);

struct TaskStatus {
  std::string id;
  std::string state;     // e.g. "pending", "active", "done", "failed", "skipped"
  std::string reason;    // empty unless failed / skipped / rejected
};
nlohmann::json ToJson(const std::vector<TaskStatus>& tasks);   // {tasks: [...]}

// Server::Publish with the right topic and type.
void PublishRobotState(Server& server, const RobotState& state);
void PublishTaskStatus(Server& server, const std::vector<TaskStatus>& tasks);

}  // namespace waco::rosbridge::operator_api
