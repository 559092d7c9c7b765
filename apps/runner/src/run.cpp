#include "waco/runner/run.hpp"

#include "waco/runner/hil.hpp"

#include "stack_recorder.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>

#include "live_view.hpp"
#include "profile_results.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/mcap/sink.hpp"
#include "waco/mcap/writer.hpp"
#include "waco/foxglove/json_schema.hpp"
#include "waco/replay/run_info.hpp"
#include "waco/render/offscreen.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/mission.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/renders.hpp"
#include "waco/runner/scripted_driver.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/stations.hpp"
#include "waco/runner/task_journal.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

json PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q(T.linear());
  return {{"position_m", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"yaw_rad", std::atan2(T.linear()(1, 0), T.linear()(0, 0))}};
}

json SensorCounts(const StreamCounts& c) {
  return {{"imu_samples", c.imu},
          {"wheel_encoder_samples", c.wheel_encoders},
          {"arm_states", c.arm_states},
          {"lidar_scans", c.lidar_scans},
          {"lidar_points_per_scan_mean", c.lidar_scans ? double(c.lidar_points) / c.lidar_scans : 0.0},
          {"laser_distance_readings", c.laser_readings},
          {"laser_no_returns", c.laser_no_returns},
          {"commands", c.commands},
          {"rejected_commands", c.rejected_commands}};
}

// `g`: the truth at the end of the run.
json GroundTruthJson(const TruthView& sim, const sim::GroundTruth& g, const GroundTruthRecorder& gt) {
  json dots = json::array();
  for (const auto& d : sim.dots())
    dots.push_back({{"t_s", d.t_s}, {"p_building_m", {d.p_building_m.x(), d.p_building_m.y(), d.p_building_m.z()}},
                    {"component", d.component}});
  json contacts = json::array();
  for (const auto& k : sim.contacts())
    contacts.push_back(
        {{"t_s", k.t_s}, {"robot_link", k.robot_link}, {"world_geom", k.world_geom}, {"penetration_m", k.penetration_m}});
  return {{"final_base_pose", PoseJson(g.T_building_base)},
          {"final_ee_pose", PoseJson(g.T_building_ee)},
          {"distance_travelled_m", gt.distance_travelled_m()},
          {"dots", dots},
          {"contacts", contacts},
          {"collisions", contacts.size()}};
}

// Steps the run to its end: a close-up of the tool at the first dot, progress
// lines every tenth of a long run. Returns "ok" or "sim_error".
std::string RunDriverLoop(const Scenario& s, const RunOptions& opt, const TruthView& sim, LockstepExecutor& exec,
                          Renders& renders, bool& closeup_done) {
  constexpr double kProgressMinDurationS = 30.0;   // shorter runs log no progress
  std::size_t dots_seen = 0;
  double next_progress = s.duration_s / 10.0;
  std::string status = "ok";
  exec.RunUntil(s.duration_s, [&]() {
    if (sim.dots().size() > dots_seen) {
      dots_seen = sim.dots().size();
      if (!closeup_done) {
        renders.ToolCloseup("tool_closeup");
        closeup_done = true;
      }
    }
    if (opt.progress && s.duration_s >= kProgressMinDurationS && sim.Now() >= next_progress) {
      spdlog::info("{}: {:.0f}% ({:.1f} of {:.1f} s simulated)", s.name, 100.0 * sim.Now() / s.duration_s, sim.Now(),
                   s.duration_s);
      next_progress += s.duration_s / 10.0;
    }
    if (sim.mujoco_warnings() > 0) {
      status = "sim_error";
      return true;
    }
    if (StopRequested()) {
      status = "interrupted";
      return true;
    }
    return false;
  });
  return status;
}

// A scripted-driver run: the driver (and the estimator, when the scenario has
// one, listening) until duration_s, pictures at the end. Its wall time is the
// simulation's alone (rendering and writing excluded).
std::string RunDriver(const Scenario& s, const RunOptions& opt, json& r) {
  const auto wall0 = Clock::now();
  const std::string log_dir = opt.out_dir + "/log";
  const World world = LoadWorld(s);
  SimRig rig(world, s.sim, s.start, s.seed, s.record, log_dir, opt.bus);
  ScriptedDriver driver(rig.mux.NewClient("driver"), common::BaseGeometryFromModel(world.robot), s.driver);
  const SimTruth truth(rig.sim);
  // The run's log besides the hal streams (docs/logs.md): the building and the
  // robot's fixed frames at t = 0, ground truth at its rate.
  LogChannels log(opt.bus);
  RecordFixedContent(log, s, world, true);
  TruthTopics truth_topics(log);
  GroundTruthRecorder gt(truth, log_dir, s.record.flush_every_s, &truth_topics);
  LockstepExecutor exec(rig.sim);
  exec.Add("driver", &driver, 0.01);
  std::unique_ptr<EstimatorComponent> estimator;
  std::unique_ptr<EstimatorMetrics> est_metrics;
  if (s.stack.estimator) {
    estimator = std::make_unique<EstimatorComponent>(
        rig.mux.NewClient("estimator"), MakeEstimatorNode(s, world.robot, rig.sim.Info().wheel_encoder_ticks_per_rev));
    exec.Add("estimator", estimator.get(), kEstimatorPeriodS);
    est_metrics = std::make_unique<EstimatorMetrics>(truth, estimator->node(), s.metrics, log_dir, s.record.flush_every_s);
    exec.Add("estimator_metrics", est_metrics.get(), 0.02);
  }
  std::unique_ptr<StackRecorder> stack_recorder;   // the estimator's outputs, when there is one
  if (estimator) {
    const estimation::EstimatorNode* node = &estimator->node();
    stack_recorder = std::make_unique<StackRecorder>(
        log, nullptr, [node](double t) { return node->Estimate(t); }, &estimator->mutable_node(), world.robot);
    exec.Add("stack_recorder", stack_recorder.get(), 0.01);
  }
  exec.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);

  Renders renders(s, truth, opt.out_dir, opt.render);
  bool closeup_done = false;
  const std::string status = RunDriverLoop(s, opt, truth, exec, renders, closeup_done);
  // Off-screen rendering is not simulation: its time is reported on its own.
  r["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall0).count() - renders.seconds();
  rig.rec.Deactivate();   // wheels stopped, arm held: every way out of a run
  rig.rec.Flush();
  const sim::GroundTruth g = rig.sim.Truth();
  renders.EndPictures(g);
  if (!closeup_done) renders.ToolCloseup("tool_closeup");

  json events = json::array();
  for (const auto& e : driver.events()) events.push_back({{"t_s", e.t_s}, {"what", e.what}});
  r["sim_time_s"] = rig.sim.Now();
  r["render_wall_time_s"] = renders.seconds();
  r["physics_timestep_s"] = rig.sim.timestep_s();
  r["sensors"] = SensorCounts(rig.rec.counts());
  r["recording"]["hal"] = CostJson(rig.rec.cost());
  r["ground_truth"] = GroundTruthJson(truth, g, gt);
  r["recording"]["stack"] = log.Summary();
  r["driver"] = {{"steps_total", s.driver.size()}, {"completed", driver.Done()}, {"hal_errors", driver.hal_errors()}};
  if (est_metrics) r["estimator"] = est_metrics->Summary();
  r["mujoco_warnings"] = rig.sim.mujoco_warnings();
  r["renders"] = renders.written();
  if (!renders.errors().empty()) r["render_errors"] = renders.errors();
  r["events"] = events;
  return status;
}

// A sink that counts the wall time its inner sink takes on the producer's
// thread (the MCAP writer's appends; its compression runs on its own thread).
class TimedSink final : public mcap::MessageSink {
 public:
  explicit TimedSink(mcap::MessageSink& inner) : inner_(inner) {}
  void AddSchema(const mcap::Schema& schema) override { inner_.AddSchema(schema); }
  void AddChannel(const mcap::Channel& channel) override { inner_.AddChannel(channel); }
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::string_view data) override {
    const auto t0 = Clock::now();
    inner_.Write(channel_id, sequence, log_time_ns, publish_time_ns, data);
    seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  double seconds() const { return seconds_; }

 private:
  mcap::MessageSink& inner_;
  double seconds_ = 0.0;
};

// The run's message bus and, with record.mcap, DIR/run.mcap attached to it
// (docs/logs.md). With record.bus_thread the bus encodes and writes on its own
// thread. The file is closed (its summary written) by Close(), after the bus
// has drained, before results.json is written and the run folder swapped in; a
// run that throws leaves the file, drained by the bus's destructor and closed
// by the writer's, in the staging folder.
class McapRecording {
 public:
  McapRecording(const RecordParams& record, const std::string& dir)
      : bus_(mcap::Bus::Params{record.bus_thread, kBusQueueBytes, record.thread_nice}) {
    if (!record.mcap) return;
    mcap::Writer::Params params;
    params.compression = record.mcap_compression;
    params.zstd_level = record.mcap_zstd_level;
    params.thread_nice = record.thread_nice;
    writer_ = std::make_unique<mcap::Writer>(dir + "/" + kMcapFile, params);
    timed_ = std::make_unique<TimedSink>(*writer_);
    bus_.Attach(timed_.get());
  }
  mcap::Bus& bus() { return bus_; }
  // Drains the bus and closes the file; results.json's recording.mcap (null
  // without record.mcap). `wall_time_s`: the wall times, left out of the
  // determinism tests' comparison as one field.
  json Close() {
    const bool threaded = bus_.threaded();
    const auto t0 = Clock::now();
    bus_.Stop();   // every message in the sinks (the live view's too)
    const double drain_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!writer_) return nullptr;
    const auto t1 = Clock::now();
    writer_->Close();
    const double close_s = std::chrono::duration<double>(Clock::now() - t1).count();
    json per_topic = json::object();
    for (const mcap::Channel& c : bus_.channels()) per_topic[c.topic] = bus_.Count(c.id);
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(writer_->path(), ec);
    const mcap::Bus::Stats st = bus_.stats();
    json j = {{"path", kMcapFile},
              {"bytes", ec ? 0 : bytes},
              {"messages", writer_->message_count()},
              {"messages_per_topic", per_topic},
              {"bus_thread", threaded},
              {"thread_errors", st.errors},
              {"writer_wall_time_s", timed_->seconds() + close_s},
              {"close_wall_time_s", drain_s + close_s},
              {"wall_time_s",
               {{"post_blocked_s", st.post_blocked_s},
                {"drain_s", drain_s},
                {"recording_thread_busy_s", st.thread_busy_s},
                {"recording_thread_encode_s", st.thread_encode_s},
                {"recording_thread_writer_append_s", timed_->seconds()},
                {"writer_thread_busy_s", writer_->thread_busy_s()},
                {"queue_bytes_peak", st.queue_bytes_peak}}}};
    if (st.errors > 0) j["first_thread_error"] = st.first_error;
    return j;
  }

 private:
  // Bytes queued for the bus's thread before the run blocks: about 100 LiDAR
  // sweeps, a few seconds of a run at 10x real time.
  static constexpr std::size_t kBusQueueBytes = 64ull << 20;
  // Destroyed in reverse: the bus (draining into the writer) before the writer.
  std::unique_ptr<mcap::Writer> writer_;
  std::unique_ptr<TimedSink> timed_;
  mcap::Bus bus_;
};

// What recording cost the run's thread (wall s): the hal and stack recorders'
// encoding, copying, posting and waiting, the CSV logs, draining and closing
// the file; and its share of the run's wall time. Into recording.mcap.wall_time_s.
void RunThreadCost(json& r) {
  json& rec = r["recording"];
  if (!rec.contains("mcap")) return;
  double run_thread_s = rec["mcap"].value("close_wall_time_s", 0.0);
  if (rec.contains("hal")) run_thread_s += rec["hal"].value("mcap_wall_time_s", 0.0) + rec["hal"].value("csv_wall_time_s", 0.0);
  if (rec.contains("stack")) run_thread_s += rec["stack"].value("wall_time_s", 0.0);
  json& wall = rec["mcap"]["wall_time_s"];
  wall["run_thread_s"] = run_thread_s;
  const double run_wall_s = r.value("wall_time_s", 0.0);
  wall["run_thread_share"] = run_wall_s > 0.0 ? run_thread_s / run_wall_s : 0.0;
}

// What `waco replay` needs of the run, first on the bus (docs/logs.md "Replay").
void WriteRunInfo(mcap::Bus& bus, const Scenario& s, const RunOptions& opt) {
  replay::RunInfo info;
  std::error_code ec;
  const auto abs = std::filesystem::absolute(s.file, ec);
  info.scenario_file = ec ? s.file : abs.string();
  info.overrides = s.overrides;
  info.seed = s.seed;
  info.robot = ToString(opt.robot);
  info.timestep_s = opt.robot == RobotKind::kSim ? s.sim.physics.timestep_s : 0.0;
  const bool estimator = IsMission(s) ? s.stack.localization == LocalizationSource::kEstimator
                                      : s.stations.empty() && s.stack.estimator;
  info.estimator_period_s = estimator ? kEstimatorPeriodS : 0.0;
  info.build = BuildInfo().value("git", "");
  const std::uint16_t schema =
      bus.AddSchema(replay::kRunInfoSchemaName, foxglove::kSchemaEncoding, replay::RunInfoSchema());
  bus.Write(bus.AddChannel(schema, replay::kRunInfoTopic, foxglove::kMessageEncoding), 0, 0,
            replay::EncodeRunInfo(info));
}

// A run: the common header, the run's own results, wall time (unless the run
// measured its own) and real-time factor, written atomically. The run gets the
// run's message bus in its options (RunOptions::bus).
json RunAndWrite(const Scenario& s, const RunOptions& options,
                 const std::function<std::string(const Scenario&, const RunOptions&, json&)>& run) {
  common::profile::Configure(s.profile);
  common::profile::Reset();   // before the clock starts: its calibration is not the run's
  const auto wall0 = Clock::now();
  const std::unique_ptr<live::Server> live_view = StartLiveView(options);   // declared first: outlives the bus
  McapRecording recording(s.record, options.out_dir);
  if (live_view) recording.bus().Attach(live_view.get());
  RunOptions opt = options;
  // No sink, no bus: with record.mcap off and no live view nothing is encoded.
  opt.bus = s.record.mcap || live_view ? &recording.bus() : nullptr;
  if (opt.bus) WriteRunInfo(*opt.bus, s, opt);
  json r;
  r["scenario"] = s.name;
  r["scenario_file"] = s.file;
  r["seed"] = s.seed;
  r["build"] = BuildInfo();
  {
    // The thread that runs the loop, under the executor's name from the start
    // (setup and results included); "run" holds what no inner section does.
    static const common::profile::Section kRun("run");
    common::profile::NameThisThread(opt.robot == RobotKind::kSim ? "lockstep" : "realtime");
    common::profile::Scope whole(kRun);
    r["status"] = run(s, opt, r);
  }
  // The file's last chunk and summary: part of the recording's wall time.
  const auto close0 = Clock::now();
  const json mcap = recording.Close();
  if (r.contains("wall_time_s"))
    r["wall_time_s"] = r["wall_time_s"].get<double>() + std::chrono::duration<double>(Clock::now() - close0).count();
  if (!mcap.is_null()) r["recording"]["mcap"] = mcap;
  if (!r.contains("wall_time_s")) r["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall0).count();
  RunThreadCost(r);
  const double wall_s = r["wall_time_s"].get<double>();
  r["real_time_factor"] = wall_s > 0 ? r["sim_time_s"].get<double>() / wall_s : 0.0;
  // After the recording's close: its threads have ended and their CPU time is final.
  r["profile"] = ProfileResults(common::profile::Take(), r["sim_time_s"].get<double>(), wall_s);
  if (live_view) r["live"] = StopLiveView(*live_view);   // after the run's wall time: not the run's cost
  common::WriteFileAtomic(opt.out_dir + "/results.json", r.dump(2) + "\n");
  return r;
}

}  // namespace

bool IsMission(const Scenario& s) { return s.stations.empty() && (!s.mission.empty() || s.operator_link); }

std::string StagingFolder(const std::string& out_dir) {
  std::string out = out_dir;
  while (out.size() > 1 && out.back() == '/') out.pop_back();
  return out + kStagingSuffix;
}

// A folder `waco run` may replace or reuse (--out or its staging folder):
// absent, empty, or one of its own (results.json or the run marker in it).
static void CheckRunFolder(const std::string& out_dir, const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string at = "--out " + out_dir + ": " + (dir == out_dir ? "" : dir + " ");
  std::error_code ec;
  const auto st = fs::symlink_status(dir, ec);
  if (ec || st.type() == fs::file_type::not_found) return;
  if (st.type() != fs::file_type::directory)
    throw common::ConfigError(at + "exists and is not a folder; choose another --out");
  if (fs::is_empty(dir, ec) || fs::exists(fs::path(dir) / "results.json") || fs::exists(fs::path(dir) / kRunMarker))
    return;
  throw common::ConfigError(at + "is a folder that holds no waco run (no results.json); refusing to replace it: "
                                 "choose a new or empty folder");
}

json RunScenario(const Scenario& s, const RunOptions& opt) {
  const bool mission = IsMission(s);
  if (opt.robot != RobotKind::kSim && !mission)
    throw common::ConfigError(s.file + ": --robot " + ToString(opt.robot) +
                              " runs missions (tasks, goals, experiment); this scenario is a " +
                              (s.stations.empty() ? "scripted driver" : "stations") + " run: use --robot sim");
  // The run writes into a staging folder beside --out and replaces --out with
  // it as a whole at its end (also when interrupted): --out always holds one
  // run's matching results and logs, the previous run's until then. A run that
  // throws leaves --out as it was and its logs in the staging folder.
  if (opt.resume && !mission)
    throw common::ConfigError(s.file + ": --resume resumes a mission's tasks; this scenario is a " +
                              (s.stations.empty() ? "scripted driver" : "stations") + " run");
  const std::string staging = StagingFolder(opt.out_dir);
  CheckRunFolder(opt.out_dir, opt.out_dir);
  CheckRunFolder(opt.out_dir, staging);
  std::error_code ec;
  std::filesystem::remove_all(staging, ec);
  if (ec) throw common::ConfigError("--out " + opt.out_dir + ": cannot clear " + staging + ": " + ec.message());
  try {
    common::MakeDirectories(staging);
    common::WriteFileAtomic(staging + "/" + kRunMarker, s.file + "\n");
    // The resumed journal may have been the staging folder's: on disk again
    // before anything can fail.
    if (opt.resume) common::WriteFileAtomic(staging + "/" + kTaskJournalFile, JournalStart(s, opt.resume.get()));
  } catch (const std::exception& e) {
    throw common::ConfigError("--out " + opt.out_dir + ": cannot write beside it: " + e.what());
  }
  RunOptions staged = opt;
  staged.out_dir = staging;
  json r;
  try {
    if (!s.stations.empty()) r = RunAndWrite(s, staged, RunStations);
    else if (mission) r = RunAndWrite(s, staged, RunMission);
    else r = RunAndWrite(s, staged, RunDriver);
  } catch (const std::exception& e) {
    spdlog::error("{}: the run failed; {} is unchanged, this run's logs are in {}", s.name, opt.out_dir, staging);
    const auto* config = dynamic_cast<const common::ConfigError*>(&e);
    if (!config || std::string(e.what()).rfind(s.file, 0) == 0) throw;
    throw common::ConfigError(s.file + ": " + e.what());   // e.g. a start pose in a wall
  }
  common::ReplaceDirectory(staging, opt.out_dir);
  return r;
}

}  // namespace waco::runner
