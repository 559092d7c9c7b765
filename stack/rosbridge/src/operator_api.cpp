#include "waco/rosbridge/operator_api.hpp"

#include <cstring>

namespace waco::rosbridge::operator_api {

using nlohmann::json;

void Declare(Server& server) {
  for (const char* s : {kPauseService, kResumeService, kSkipService, kAbortService, kEstopService})
    server.AdvertiseService(s, kTriggerType);
  server.AdvertiseService(kSubmitTaskService, kSubmitTaskType);
  server.Advertise(kRobotStateTopic, kRobotStateType);
  server.Advertise(kTaskStatusTopic, kTaskStatusType);
  server.AcceptTopic(kOperatorCommandTopic, kOperatorCommandType);
}

const char* CommandName(Command c) {
  switch (c) {
    case Command::kPause: return "pause";
    case Command::kResume: return "resume";
    case Command::kSkip: return "skip";
    case Command::kAbort: return "abort";
    case Command::kEstop: return "estop";
  }
  return "?";
}

std::optional<Command> ParseCommand(const Request& request) {
  constexpr Command kAll[] = {Command::kPause, Command::kResume, Command::kSkip, Command::kAbort, Command::kEstop};
  if (request.kind == Request::Kind::kServiceCall) {
    const char* services[] = {kPauseService, kResumeService, kSkipService, kAbortService, kEstopService};
    for (int i = 0; i < 5; ++i)
      if (request.name == services[i]) return kAll[i];
    return std::nullopt;
  }
  if (request.name != kOperatorCommandTopic) return std::nullopt;
  auto data = request.args.find("data");
  if (data == request.args.end() || !data->is_string()) return std::nullopt;
  for (Command c : kAll)
    if (data->get<std::string>() == CommandName(c)) return c;
  return std::nullopt;
}

bool IsSubmitTask(const Request& request) {
  return request.kind == Request::Kind::kServiceCall && request.name == kSubmitTaskService;
}

std::optional<json> SubmitTaskArgs(const Request& request, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<json> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (!IsSubmitTask(request)) return fail(std::string("not a ") + kSubmitTaskService + " call");
  for (const auto& item : request.args.items())
    if (item.key() != "task")
      return fail("unknown field '" + item.key() + "' in the " + kSubmitTaskService + " request (it has only 'task')");
  auto task = request.args.find("task");
  if (task == request.args.end()) return fail("missing field 'task'");
  if (!task->is_object()) return fail(std::string("field 'task' must be an object, got ") + task->type_name());
  return *task;
}

ServiceReply TriggerReply(bool success, const std::string& message) {
  // result stays true: the call itself worked; `success` says whether the robot did it.
  return ServiceReply::Ok(json{{"success", success}, {"message", message}});
}

json ToJson(const RobotState& s) {
  return json{{"pose", {{"x", s.x_m}, {"y", s.y_m}, {"yaw", s.yaw_rad}}}, {"mode", s.mode}, {"t_s", s.t_s}};
}

json ToJson(const std::vector<TaskStatus>& tasks) {
  json list = json::array();
  for (const auto& t : tasks) list.push_back(json{{"id", t.id}, {"state", t.state}, {"reason", t.reason}});
  return json{{"tasks", std::move(list)}};
}

void PublishRobotState(Server& server, const RobotState& state) {
  server.Publish(kRobotStateTopic, kRobotStateType, ToJson(state));
}
void PublishTaskStatus(Server& server, const std::vector<TaskStatus>& tasks) {
  server.Publish(kTaskStatusTopic, kTaskStatusType, ToJson(tasks));
}

}  // namespace waco::rosbridge::operator_api
