#pragma once
// The task journal: a mission's progress on disk, so that a run killed or
// crashed half-way can be resumed (`waco run --resume`, docs/logs.md).
//
// DIR/task_journal.jsonl holds one JSON object per line, appended as the
// mission goes:
//   {"journal": "waco-task-journal", "version": 1, "scenario": <name>,
//    "seed": n, "mission_start": {"x_m", "y_m", "yaw_rad"}}      the first line
//   {"t_s": t, "task": id, "status": "done"|"failed"|"skipped", "reason": r}
//                                                                a task ended
//   {"t_s": t, "pose": {"x_m", "y_m", "yaw_rad"}, "source": "truth"|"estimate"}
//                                                                where the robot was
// A task's line is written and fdatasync'ed in the manager cycle it ended in;
// pose lines go out every `pose_every_s` (the kernel keeps them when the
// process dies). A resumed run copies the ended tasks into its own journal
// first, so it can be resumed again.
//
// The journal component runs on the executor's thread, after the manager.

#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "waco/manager/manager.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

inline constexpr const char* kTaskJournalFile = "task_journal.jsonl";

struct JournalTask {
  double t_s = 0.0;
  std::string id;
  std::string status;   // done, failed or skipped
  std::string reason;
};

// What a resumed run takes from the journal of the run it resumes.
struct Resume {
  std::string file;                 // the journal read
  sim::StartPose mission_start;     // the first run's start: random goals are drawn from it
  std::vector<JournalTask> ended;   // tasks that ended, in order; not run again
  // The newest pose line (x_m, y_m, yaw_rad) and its source; none before the first.
  std::optional<std::array<double, 3>> last_pose;
  std::string last_pose_source;
  bool Ended(const std::string& task_id) const;
};

// Where `waco run --resume --out DIR` finds the journal: the staging folder of
// a run that died (DIR.partial), else DIR's own (an interrupted or finished
// run). Throws common::ConfigError naming both when neither has one.
std::string FindJournal(const std::string& out_dir);

// Reads a journal for `scenario`. Throws common::ConfigError "file:line: ..."
// for a malformed line, a scenario or seed other than the journal's; an
// incomplete last line (a write cut short by the crash) is skipped.
Resume ReadJournal(const std::string& path, const Scenario& scenario);

// A journal's first lines: the header and, for a resumed run, the tasks that
// ended before (carried over, marked "resumed").
std::string JournalStart(const Scenario& scenario, const Resume* resume);

// The robot's start for a resumed run: where it was last seen (the truth in
// the twin; the estimate on hardware), the arm in the scenario's start
// posture; the scenario's start when the journal has no pose yet.
sim::StartPose ResumeStart(const Resume& resume, const sim::StartPose& scenario_start);

class TaskJournal final : public Component {
 public:
  // Creates `path` (truncating), writes the header and `resume`'s ended tasks.
  // `truth` may be null (no ground truth): poses come from `estimate` then.
  // Throws std::runtime_error naming the path when it cannot be written.
  TaskJournal(const std::string& path, const Scenario& scenario, const Resume* resume,
              const manager::Manager& manager, const TruthView* truth, manager::EstimateSource estimate,
              double pose_every_s);
  ~TaskJournal() override;
  TaskJournal(const TaskJournal&) = delete;
  TaskJournal& operator=(const TaskJournal&) = delete;

  void Tick(double t_s) override;
  int lines_written() const { return lines_; }
  const std::string& error() const { return error_; }   // the first failed write; empty: none

 private:
  void Append(const std::string& line);
  void Sync();   // fdatasync: the lines so far survive a power loss too
  void WritePose(double t_s);
  std::string path_;
  int fd_ = -1;
  const manager::Manager& manager_;
  const TruthView* truth_;
  manager::EstimateSource estimate_;
  double pose_every_s_;
  double next_pose_t_s_ = 0.0;
  std::set<std::string> journaled_;
  int lines_ = 0;
  std::string error_;
};

}  // namespace waco::runner
