#include "waco/runner/operator_link.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <type_traits>
#include <utility>

#include "waco/common/config.hpp"
#include "waco/rosbridge/operator_api.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/scenario.hpp"

namespace waco::runner {

using nlohmann::json;
namespace api = rosbridge::operator_api;

void OperatorLinkParams::Validate() const {
  server.Validate();
  common::RequirePositive(state_period_s, "state_period_s");
  common::RequirePositive(status_period_s, "status_period_s");
  common::RequireNonNegative(pace_real_time_factor, "pace_real_time_factor");
}

manager::ManagedTask ManagedTaskFromResolved(const task_interface::ResolvedTask& r) {
  manager::ManagedTask t;
  t.id = r.spec.id;
  t.type = r.spec.type == task_interface::TaskType::kReach ? manager::TaskType::kReach : manager::TaskType::kMark;
  t.geometry = r.geometry;
  t.hal = r.spec.hal;
  t.location = r.spec.location.empty() ? r.spec.id : r.spec.location;
  t.group = r.spec.group;
  for (const auto& d : r.dots) {
    manager::MarkJob j;
    j.id = d.id;
    j.geometry = r.geometry;
    j.geometry.point_m = d.p_building_m;
    t.dots.push_back(j);
  }
  return t;
}

namespace {

// Checks that every field a JSON object gives has the JSON type of the Params
// member it sets (the YAML loader alone would read the string "1.5" as a number
// and "true" as a boolean, since YAML scalars carry no type). Unknown keys are
// left to the loader, which refuses them.
class JsonTypeCheck {
 public:
  JsonTypeCheck(const json& object, std::string path) : object_(object), path_(std::move(path)) {}
  template <class T>
  void operator()(const char* key, T& field) {
    const auto it = object_.find(key);
    if (it != object_.end()) Check(*it, path_ + "." + key, field);
  }

 private:
  [[noreturn]] static void Fail(const std::string& path, const char* expected, const json& v) {
    throw common::ConfigError("rosbridge " + std::string(api::kSubmitTaskService) + ": " + path + ": expected " +
                              expected + ", got " + v.type_name() + " " + ShortDump(v));
  }
  template <class T>
  static void Check(const json& v, const std::string& path, T& field) {
    if constexpr (common::HasVisitFields<T>::value) {
      if (!v.is_object()) Fail(path, "an object", v);
      JsonTypeCheck nested(v, path);
      field.VisitFields(nested);
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!v.is_boolean()) Fail(path, "true or false", v);
    } else if constexpr (std::is_integral_v<T>) {
      if (!v.is_number_integer()) Fail(path, "a whole number", v);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!v.is_number()) Fail(path, "a number", v);
    } else if constexpr (std::is_same_v<T, std::string> || std::is_enum_v<T>) {
      if (!v.is_string()) Fail(path, "a string", v);
    } else {
      static_assert(std::is_base_of_v<Eigen::MatrixBase<T>, T>, "a TaskSpec field type this check does not know");
      if (!v.is_array()) Fail(path, "a list of numbers", v);
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!v[i].is_number()) Fail(path + "[" + std::to_string(i) + "]", "a number", v[i]);
    }
  }
  const json& object_;
  std::string path_;
};

}  // namespace

task_interface::TaskSpec TaskSpecFromJson(const json& task) {
  task_interface::TaskSpec spec;
  JsonTypeCheck types(task, "task");
  spec.VisitFields(types);
  // JSON is YAML's flow style: the scenario loader's checks (unknown fields,
  // finite numbers, ranges) apply as they are.
  const YAML::Node node = YAML::Load(task.dump());
  const common::ConfigContext ctx{"rosbridge " + std::string(api::kSubmitTaskService), "task"};
  common::LoadParams(node, ctx, spec);
  if (spec.id.empty()) common::ThrowConfigError(ctx.Child("id"), node["id"], "a task needs an id");
  return spec;
}

OperatorLink::OperatorLink(const OperatorLinkParams& params, manager::Manager& manager,
                           const task_interface::TaskInterface& tasks, manager::EstimateSource estimate,
                           std::map<std::string, sim::ReferencePoint> locations)
    : params_(params),
      manager_(manager),
      tasks_(tasks),
      estimate_(std::move(estimate)),
      locations_(std::move(locations)) {
  params_.Validate();
  server_ = std::make_unique<rosbridge::Server>(params_.server);
  api::Declare(*server_);
}

OperatorLink::~OperatorLink() = default;

rosbridge::ServiceReply OperatorLink::Handle(const rosbridge::Request& r, double t) {
  ++requests_;
  if (const auto c = api::ParseCommand(r)) {
    ++commands_;
    switch (*c) {
      case api::Command::kPause: manager_.Pause(t); break;
      case api::Command::kResume: manager_.Resume(t); break;
      case api::Command::kSkip: manager_.Skip(t); break;
      case api::Command::kAbort: manager_.Abort(t); break;
      case api::Command::kEstop: manager_.EmergencyStop(t); break;
    }
    return api::TriggerReply(true, std::string(api::CommandName(*c)) + " at t = " + std::to_string(t) + " s");
  }
  if (api::IsSubmitTask(r)) {
    std::string error;
    const auto args = api::SubmitTaskArgs(r, &error);
    if (!args) {
      ++rejected_;
      return api::TriggerReply(false, error);
    }
    task_interface::TaskSpec spec;
    try {
      spec = TaskSpecFromJson(*args);
    } catch (const std::exception& e) {
      ++rejected_;
      return api::TriggerReply(false, e.what());
    }
    if (const std::string error = ApplyLocationDefaults(locations_, spec, args->contains("position_m")); !error.empty()) {
      ++rejected_;
      return api::TriggerReply(false, "task '" + spec.id + "' rejected: location: " + error);
    }
    for (const auto& existing : manager_.tasks())
      if (existing.id == spec.id) {
        ++rejected_;
        return api::TriggerReply(false, "a task with id '" + spec.id + "' exists already");
      }
    const task_interface::Resolution res = tasks_.Resolve(spec);
    if (!res.task) {
      ++rejected_;
      return api::TriggerReply(false, "task '" + spec.id + "' rejected: " + res.reason);
    }
    manager_.AddTask(ManagedTaskFromResolved(*res.task));   // task_status goes out at the end of this Tick
    ++submitted_;
    return api::TriggerReply(true, "task '" + spec.id + "' queued (" + std::to_string(manager_.tasks().size()) +
                                       " tasks in the list)");
  }
  // Declared names only reach here; an operator_command with another word.
  return api::TriggerReply(false, "not an operator command");
}

void OperatorLink::Tick(double t) {
  if (params_.pace_real_time_factor > 0.0) {
    if (t0_ < 0.0) {
      t0_ = t;
      wall0_ = std::chrono::steady_clock::now();
    }
    const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>((t - t0_) / params_.pace_real_time_factor));
    std::this_thread::sleep_until(due);
  }
  server_->Drain([this, t](const rosbridge::Request& r) { return Handle(r, t); });
  if (t >= next_state_t_ - 1e-9) {
    next_state_t_ = t + params_.state_period_s;
    api::RobotState st;
    st.t_s = t;
    st.mode = manager::ToString(manager_.mode());
    if (const auto e = estimate_ ? estimate_(t) : std::nullopt) {
      st.x_m = e->T_building_base.p.x();
      st.y_m = e->T_building_base.p.y();
      st.yaw_rad = std::atan2(e->T_building_base.R(1, 0), e->T_building_base.R(0, 0));
    }
    api::PublishRobotState(*server_, st);
  }
  std::vector<api::TaskStatus> list;
  for (const auto& task : manager_.tasks())
    list.push_back({task.id, task_interface::ToString(task.status), task.reason});
  auto same = [](const api::TaskStatus& a, const api::TaskStatus& b) {
    return a.id == b.id && a.state == b.state && a.reason == b.reason;
  };
  const bool changed = !std::equal(list.begin(), list.end(), last_status_.begin(), last_status_.end(), same);
  if (t >= next_status_t_ - 1e-9 || changed) {
    next_status_t_ = t + params_.status_period_s;
    api::PublishTaskStatus(*server_, list);
    last_status_ = std::move(list);
  }
}

json OperatorLink::Stats() const {
  const rosbridge::ServerStats s = server_->Stats();
  return {{"port", server_->port()},           {"requests", requests_},       {"commands", commands_},
          {"tasks_submitted", submitted_},     {"tasks_rejected", rejected_}, {"connections", s.connections},
          {"published", s.published},          {"errors", s.errors},
          {"refused_handshakes", s.refused_handshakes}, {"auth_refusals", s.auth_refusals},
          {"rate_limited", s.rate_limited}};
}

}  // namespace waco::runner
