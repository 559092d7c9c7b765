// The robot side of the real-client tests (run_node_client.sh): a rosbridge
// server on an ephemeral port with the operator API, answering polled requests
// from a 100 Hz loop the way the runner's lockstep loop would, and publishing
// robot_state and task_status. Prints "PORT <n>" once listening. Exits after
// /waco/abort (0 when everything the client was meant to send arrived intact,
// 1 otherwise; with --security, 0 once aborted: that client checks the
// refusals itself) or after --timeout-s seconds (2); a server that cannot start
// (bad settings) prints "error: <why>" and exits 3.
// Server settings: --host H, --token-file F, --allowed-origin O (repeatable),
// --max-clients N, --max-message-bytes N, --max-messages-per-s R,
// --message-burst N, --auth-timeout-s S.

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "waco/rosbridge/operator_api.hpp"
#include "waco/rosbridge/server.hpp"

namespace rb = waco::rosbridge;
namespace op = waco::rosbridge::operator_api;
using nlohmann::json;

namespace {

struct Options {
  double timeout_s = 60.0;
  bool security = false;
  rb::ServerParams params;
};

Options ParseOptions(int argc, char** argv) {
  Options o;
  o.params.port = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--security") {
      o.security = true;
      continue;
    }
    if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
    const std::string v = argv[++i];
    if (flag == "--timeout-s") o.timeout_s = std::stod(v);
    else if (flag == "--host") o.params.host = v;
    else if (flag == "--token-file") o.params.token_file = v;
    else if (flag == "--allowed-origin") o.params.allowed_origins.push_back(v);
    else if (flag == "--max-clients") o.params.max_clients = std::stoi(v);
    else if (flag == "--max-message-bytes") o.params.max_message_bytes = std::stoi(v);
    else if (flag == "--max-messages-per-s") o.params.max_messages_per_s = std::stod(v);
    else if (flag == "--message-burst") o.params.message_burst = std::stoi(v);
    else if (flag == "--auth-timeout-s") o.params.auth_timeout_s = std::stod(v);
    else throw std::invalid_argument("unknown flag " + flag);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  std::unique_ptr<rb::Server> server_ptr;
  try {
    opt = ParseOptions(argc, argv);
    server_ptr = std::make_unique<rb::Server>(opt.params);
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 3;
  }
  rb::Server& server = *server_ptr;
  const double timeout_s = opt.timeout_s;
  op::Declare(server);
  std::printf("PORT %d\n", server.port());
  std::fflush(stdout);

  std::string mode = "running";
  std::vector<op::TaskStatus> tasks = {{"A_wall", "done", ""}};
  json submitted;
  int commands_by_topic = 0;
  int aborted_at = -1;
  const double dt = 0.01;   // the control step
  const int max_steps = static_cast<int>(timeout_s / dt);

  auto apply = [&](op::Command c) -> std::string {
    switch (c) {
      case op::Command::kPause: mode = "paused"; return "paused";
      case op::Command::kResume: mode = "running"; return "resumed";
      case op::Command::kSkip:
        for (auto& t : tasks)
          if (t.state == "pending") {
            t.state = "skipped";
            t.reason = "operator";
            return "skipped " + t.id;
          }
        return "nothing to skip";
      case op::Command::kAbort: mode = "aborted"; return "aborted";
      case op::Command::kEstop: mode = "estop"; return "emergency stop";
    }
    return "";
  };

  int step = 0;
  for (; step < max_steps; ++step) {
    const auto wake = std::chrono::steady_clock::now() + std::chrono::milliseconds(10);
    server.Drain([&](const rb::Request& r) -> rb::ServiceReply {
      if (auto c = op::ParseCommand(r)) {
        if (r.kind == rb::Request::Kind::kTopicMessage) ++commands_by_topic;
        if (*c == op::Command::kAbort && aborted_at < 0) aborted_at = step;
        return op::TriggerReply(true, apply(*c));
      }
      if (op::IsSubmitTask(r)) {
        std::string error;
        auto task = op::SubmitTaskArgs(r, &error);
        if (!task) return op::TriggerReply(false, error);
        if (!task->contains("id") || !(*task)["id"].is_string()) return op::TriggerReply(false, "task.id must be a string");
        submitted = *task;
        tasks.push_back({(*task)["id"].get<std::string>(), "pending", ""});
        return op::TriggerReply(true, "accepted " + tasks.back().id);
      }
      return rb::ServiceReply::Failure("unhandled " + r.name);   // operator_command with another word
    });
    if (step % 5 == 0) {
      op::PublishRobotState(server, {1.0 + 0.001 * step, 2.0, 0.1, mode, step * dt});
      op::PublishTaskStatus(server, tasks);
    }
    if (aborted_at >= 0 && step > aborted_at + 10) break;
    std::this_thread::sleep_until(wake);
  }

  const rb::ServerStats stats = server.Stats();
  server.Shutdown();
  std::printf("steps %d, connections %llu, requests %llu, status errors %llu, published %llu\n", step,
              static_cast<unsigned long long>(stats.connections), static_cast<unsigned long long>(stats.requests),
              static_cast<unsigned long long>(stats.errors), static_cast<unsigned long long>(stats.published));
  std::printf("submitted task: %s\n", submitted.dump().c_str());
  if (aborted_at < 0) {
    std::printf("FAIL: timed out after %.0f s without /waco/abort\n", timeout_s);
    return 2;
  }
  if (opt.security) return 0;
  const json expected_pattern = {{"rows", 3}, {"cols", 3}, {"spacing_m", 0.05}};
  std::vector<std::string> failures;
  if (submitted.value("id", "") != "B_grid") failures.push_back("submitted task id is not B_grid");
  if (submitted.value("position_m", json()) != json({12.5, 16.0, 1.0})) failures.push_back("position_m changed in transit");
  if (submitted.value("pattern", json()) != expected_pattern) failures.push_back("pattern changed in transit");
  if (commands_by_topic < 1) failures.push_back("no valid /waco/operator_command message arrived");
  if (stats.errors < 3) failures.push_back("fewer than 3 status errors sent (malformed JSON, bad msg, unknown service)");
  for (const auto& f : failures) std::printf("FAIL: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}
