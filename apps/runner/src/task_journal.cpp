#include "waco/runner/task_journal.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/run.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

constexpr const char* kJournalTag = "waco-task-journal";
constexpr int kJournalVersion = 1;

json PoseJson(double x_m, double y_m, double yaw_rad) { return {{"x_m", x_m}, {"y_m", y_m}, {"yaw_rad", yaw_rad}}; }

// One line's object; `where` is "file:line".
void ReadHeader(const json& j, const std::string& where, const Scenario& s, Resume& r) {
  if (j.value("journal", "") != kJournalTag || j.value("version", 0) != kJournalVersion)
    throw common::ConfigError(where + ": not a waco task journal of version " + std::to_string(kJournalVersion));
  if (j.value("scenario", "") != s.name)
    throw common::ConfigError(where + ": the journal is of scenario '" + j.value("scenario", "") +
                              "', not '" + s.name + "'");
  if (j.value("seed", std::uint64_t{0}) != s.seed)
    throw common::ConfigError(where + ": the journal's seed " + std::to_string(j.value("seed", std::uint64_t{0})) +
                              " differs from the run's " + std::to_string(s.seed) +
                              " (the mission's goals would differ): give --seed");
  const json& p = j.at("mission_start");
  r.mission_start = s.start;
  r.mission_start.x_m = p.at("x_m").get<double>();
  r.mission_start.y_m = p.at("y_m").get<double>();
  r.mission_start.yaw_rad = p.at("yaw_rad").get<double>();
}

void ReadRecord(const json& j, Resume& r) {
  if (j.contains("task")) {
    r.ended.push_back({j.at("t_s").get<double>(), j.at("task").get<std::string>(), j.at("status").get<std::string>(),
                       j.value("reason", "")});
  } else if (j.contains("pose")) {
    const json& p = j.at("pose");
    const std::array<double, 3> pose{p.at("x_m").get<double>(), p.at("y_m").get<double>(), p.at("yaw_rad").get<double>()};
    for (double v : pose)
      if (!std::isfinite(v)) throw std::invalid_argument("a pose value is not finite");
    r.last_pose = pose;
    r.last_pose_source = j.at("source").get<std::string>();
  } else {
    throw std::invalid_argument("neither a task nor a pose record");
  }
}

}  // namespace

bool Resume::Ended(const std::string& task_id) const {
  for (const auto& t : ended)
    if (t.id == task_id) return true;
  return false;
}

std::string FindJournal(const std::string& out_dir) {
  const std::string staged = StagingFolder(out_dir) + "/" + kTaskJournalFile;
  const std::string own = out_dir + "/" + kTaskJournalFile;
  if (std::filesystem::is_regular_file(staged)) return staged;
  if (std::filesystem::is_regular_file(own)) return own;
  throw common::ConfigError("--resume: no task journal in " + staged + " (a run that died) or " + own +
                            " (an interrupted run): nothing to resume");
}

Resume ReadJournal(const std::string& path, const Scenario& s) {
  const std::string text = common::ReadInputFile(path, common::kMaxConfigFileBytes);
  Resume r;
  r.file = path;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  const bool complete = !text.empty() && text.back() == '\n';
  while (std::getline(in, line)) {
    ++n;
    const std::string where = path + ":" + std::to_string(n);
    const bool last = in.peek() == std::char_traits<char>::eof();
    if (last && !complete) break;   // cut short by the crash: not a record
    try {
      const json j = json::parse(line);
      if (n == 1) ReadHeader(j, where, s, r);
      else ReadRecord(j, r);
    } catch (const common::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw common::ConfigError(where + ": malformed journal line: " + e.what());
    }
  }
  if (n == 0 || (n == 1 && !complete)) throw common::ConfigError(path + ": the task journal is empty");
  return r;
}

std::string JournalStart(const Scenario& s, const Resume* resume) {
  const sim::StartPose& start = resume ? resume->mission_start : s.start;
  std::string text = json{{"journal", kJournalTag},
                          {"version", kJournalVersion},
                          {"scenario", s.name},
                          {"seed", s.seed},
                          {"mission_start", PoseJson(start.x_m, start.y_m, start.yaw_rad)}}
                         .dump() +
                     "\n";
  if (resume)
    for (const JournalTask& t : resume->ended)
      text += json{{"t_s", t.t_s}, {"task", t.id}, {"status", t.status}, {"reason", t.reason}, {"resumed", true}}
                  .dump() +
              "\n";
  return text;
}

sim::StartPose ResumeStart(const Resume& resume, const sim::StartPose& scenario_start) {
  sim::StartPose p = scenario_start;
  if (!resume.last_pose) return p;
  p.x_m = (*resume.last_pose)[0];
  p.y_m = (*resume.last_pose)[1];
  p.yaw_rad = (*resume.last_pose)[2];
  return p;
}

TaskJournal::TaskJournal(const std::string& path, const Scenario& s, const Resume* resume,
                         const manager::Manager& manager, const TruthView* truth, manager::EstimateSource estimate,
                         double pose_every_s)
    : path_(path), manager_(manager), truth_(truth), estimate_(std::move(estimate)), pose_every_s_(pose_every_s) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the task journal: " + std::strerror(errno));
  std::istringstream start(JournalStart(s, resume));
  for (std::string line; std::getline(start, line);) Append(line);
  if (resume)
    for (const JournalTask& t : resume->ended) journaled_.insert(t.id);
  Sync();
}

TaskJournal::~TaskJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void TaskJournal::Sync() {
  if (::fdatasync(fd_) != 0 && error_.empty()) error_ = path_ + ": " + std::strerror(errno);
}

void TaskJournal::Append(const std::string& line) {
  const std::string text = line + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd_, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      if (error_.empty()) error_ = path_ + ": " + std::strerror(errno);
      return;
    }
    done += static_cast<std::size_t>(w);
  }
  ++lines_;
}

void TaskJournal::WritePose(double t_s) {
  if (truth_) {
    const sim::GroundTruth g = truth_->Truth();
    const Eigen::Vector3d p = g.T_building_base.translation();
    Append(json{{"t_s", t_s}, {"pose", PoseJson(p.x(), p.y(), common::YawOf(g.T_building_base.linear()))},
                {"source", "truth"}}
               .dump());
    return;
  }
  if (const auto e = estimate_(t_s))
    Append(json{{"t_s", t_s}, {"pose", PoseJson(e->T_building_base.p.x(), e->T_building_base.p.y(),
                                                 common::YawOf(e->T_building_base.R))},
                {"source", "estimate"}}
               .dump());
}

void TaskJournal::Tick(double t_s) {
  bool ended = false;
  for (const manager::ManagedTask& t : manager_.tasks()) {
    if (!task_interface::IsFinal(t.status) || journaled_.count(t.id)) continue;
    Append(json{{"t_s", t_s}, {"task", t.id}, {"status", task_interface::ToString(t.status)}, {"reason", t.reason}}
               .dump());
    journaled_.insert(t.id);
    ended = true;
  }
  if (ended) Sync();
  if (t_s >= next_pose_t_s_) {
    WritePose(t_s);
    next_pose_t_s_ = t_s + pose_every_s_;
  }
}

}  // namespace waco::runner
