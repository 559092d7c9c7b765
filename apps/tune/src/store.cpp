#include "waco/tune/store.hpp"

#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/random.hpp"

namespace waco::tune {

using nlohmann::json;

namespace {

const char* const kSchema = R"(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS candidates(
  phase TEXT NOT NULL, evaluation INTEGER NOT NULL,
  normalized TEXT NOT NULL, real TEXT NOT NULL,
  objective REAL NOT NULL, runs INTEGER NOT NULL, failed_runs INTEGER NOT NULL,
  PRIMARY KEY(phase, evaluation));
CREATE TABLE IF NOT EXISTS runs(
  key TEXT PRIMARY KEY, scenario TEXT NOT NULL, seed INTEGER NOT NULL, overrides TEXT NOT NULL,
  out_dir TEXT NOT NULL, state TEXT NOT NULL, exit_code INTEGER NOT NULL, error TEXT NOT NULL,
  wall_s REAL NOT NULL, attempts INTEGER NOT NULL, failures TEXT NOT NULL, figures TEXT NOT NULL,
  value REAL NOT NULL, results_path TEXT NOT NULL, results TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS candidate_runs(
  phase TEXT NOT NULL, evaluation INTEGER NOT NULL, position INTEGER NOT NULL, key TEXT NOT NULL,
  PRIMARY KEY(phase, evaluation, position));
)";

// A prepared statement that finalizes itself; binds by 1-based position.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& file) : db_(db), file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) Fail("prepare");
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(st_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(st_, i, v)); }
  Statement& Bind(int i, long long v) { return Check(sqlite3_bind_int64(st_, i, v)); }
  // True while a row is there.
  bool Step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) Fail("step");
    return false;
  }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(st_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  double Real(int col) const { return sqlite3_column_double(st_, col); }
  long long Int(int col) const { return sqlite3_column_int64(st_, col); }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK) Fail("bind");
    return *this;
  }
  [[noreturn]] void Fail(const char* what) const {
    throw std::runtime_error(file_ + ": sqlite " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
  std::string file_;
};

json ToJson(const std::vector<double>& v) { return json(v); }
json ToJson(const std::vector<std::string>& v) { return json(v); }

StoredRun ReadRun(const Statement& q) {
  StoredRun r;
  r.spec.key = r.outcome.key = q.Text(0);
  r.spec.scenario = q.Text(1);
  r.spec.seed = static_cast<std::uint64_t>(q.Int(2));
  r.spec.overrides = json::parse(q.Text(3)).get<std::vector<std::string>>();
  r.spec.out_dir = q.Text(4);
  r.outcome.state = common::EnumFromName<RunState>(q.Text(5)).value_or(RunState::kLost);
  r.outcome.exit_code = static_cast<int>(q.Int(6));
  r.outcome.error = q.Text(7);
  r.outcome.wall_s = q.Real(8);
  r.outcome.attempts = static_cast<int>(q.Int(9));
  r.failures = json::parse(q.Text(10)).get<std::vector<std::string>>();
  r.figures = json::parse(q.Text(11));
  r.value = q.Real(12);
  r.outcome.results_path = q.Text(13);
  r.results = q.Text(14);
  return r;
}

const char* const kRunColumns =
    "key, scenario, seed, overrides, out_dir, state, exit_code, error, wall_s, attempts, failures, figures, value, "
    "results_path, results";

}  // namespace

Store::Store(const std::string& path, bool resume) : path_(path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !resume)
    throw std::runtime_error(path + ": a tuning store exists already; pass --resume to continue it, or choose "
                             "another --out");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error(path + ": cannot open the tuning store: " + why);
  }
  try {
    // WAL: a committed transaction survives the process being killed.
    Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
    Exec(kSchema);
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

Store::~Store() { sqlite3_close(db_); }

void Store::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw std::runtime_error(path_ + ": sqlite: " + why);
  }
}

std::optional<StoredRun> Store::FindRun(const std::string& key) const {
  Statement q(db_, std::string("SELECT ") + kRunColumns + " FROM runs WHERE key = ?", path_);
  q.Bind(1, key);
  if (!q.Step()) return std::nullopt;
  return ReadRun(q);
}

void Store::PutRun(const StoredRun& r) {
  Statement q(db_, std::string("INSERT OR REPLACE INTO runs(") + kRunColumns +
                       ") VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
              path_);
  q.Bind(1, r.spec.key).Bind(2, r.spec.scenario).Bind(3, static_cast<long long>(r.spec.seed));
  q.Bind(4, ToJson(r.spec.overrides).dump()).Bind(5, r.spec.out_dir);
  q.Bind(6, std::string(common::EnumName(r.outcome.state))).Bind(7, static_cast<long long>(r.outcome.exit_code));
  q.Bind(8, r.outcome.error).Bind(9, r.outcome.wall_s).Bind(10, static_cast<long long>(r.outcome.attempts));
  q.Bind(11, ToJson(r.failures).dump()).Bind(12, r.figures.dump()).Bind(13, r.value);
  q.Bind(14, r.outcome.results_path).Bind(15, r.results);
  q.Step();
}

void Store::PutCandidate(const StoredCandidate& c) {
  Exec("BEGIN IMMEDIATE");
  try {
    Statement q(db_,
                "INSERT OR REPLACE INTO candidates(phase, evaluation, normalized, real, objective, runs, failed_runs) "
                "VALUES(?, ?, ?, ?, ?, ?, ?)",
                path_);
    q.Bind(1, c.phase).Bind(2, static_cast<long long>(c.evaluation)).Bind(3, ToJson(c.normalized).dump());
    q.Bind(4, ToJson(c.real).dump()).Bind(5, c.objective).Bind(6, static_cast<long long>(c.runs));
    q.Bind(7, static_cast<long long>(c.failed_runs));
    q.Step();
    Statement del(db_, "DELETE FROM candidate_runs WHERE phase = ? AND evaluation = ?", path_);
    del.Bind(1, c.phase).Bind(2, static_cast<long long>(c.evaluation));
    del.Step();
    for (std::size_t i = 0; i < c.run_keys.size(); ++i) {
      Statement ins(db_, "INSERT INTO candidate_runs(phase, evaluation, position, key) VALUES(?, ?, ?, ?)", path_);
      ins.Bind(1, c.phase).Bind(2, static_cast<long long>(c.evaluation)).Bind(3, static_cast<long long>(i));
      ins.Bind(4, c.run_keys[i]);
      ins.Step();
    }
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<StoredCandidate> Store::Candidates(const std::string& phase) const {
  std::vector<StoredCandidate> out;
  Statement q(db_,
              "SELECT evaluation, normalized, real, objective, runs, failed_runs FROM candidates WHERE phase = ? "
              "ORDER BY evaluation",
              path_);
  q.Bind(1, phase);
  while (q.Step()) {
    StoredCandidate c;
    c.phase = phase;
    c.evaluation = static_cast<int>(q.Int(0));
    c.normalized = json::parse(q.Text(1)).get<std::vector<double>>();
    c.real = json::parse(q.Text(2)).get<std::vector<double>>();
    c.objective = q.Real(3);
    c.runs = static_cast<int>(q.Int(4));
    c.failed_runs = static_cast<int>(q.Int(5));
    out.push_back(std::move(c));
  }
  for (StoredCandidate& c : out) {
    Statement k(db_, "SELECT key FROM candidate_runs WHERE phase = ? AND evaluation = ? ORDER BY position", path_);
    k.Bind(1, phase).Bind(2, static_cast<long long>(c.evaluation));
    while (k.Step()) c.run_keys.push_back(k.Text(0));
  }
  return out;
}

std::vector<StoredRun> Store::Runs() const {
  std::vector<StoredRun> out;
  Statement q(db_, std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY key", path_);
  while (q.Step()) out.push_back(ReadRun(q));
  return out;
}

std::optional<std::string> Store::Meta(const std::string& key) const {
  Statement q(db_, "SELECT value FROM meta WHERE key = ?", path_);
  q.Bind(1, key);
  if (!q.Step()) return std::nullopt;
  return q.Text(0);
}

void Store::SetMeta(const std::string& key, const std::string& value) {
  Statement q(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", path_);
  q.Bind(1, key).Bind(2, value);
  q.Step();
}

std::pair<std::optional<double>, int> MeanFigure(const StoredCandidate& c, const std::map<std::string, StoredRun>& runs,
                                                 const std::string& term) {
  double sum = 0;
  int n = 0, missing = 0;
  for (const std::string& k : c.run_keys) {
    const nlohmann::json& f = runs.at(k).figures;
    if (f.contains(term) && f[term].is_number()) {
      sum += f[term].get<double>();
      ++n;
    } else {
      ++missing;
    }
  }
  return {n ? std::optional<double>(sum / n) : std::nullopt, missing};
}

std::vector<std::pair<std::string, StoredCandidate>> ValidationCandidates(const Store& store,
                                                                          const std::vector<std::string>& baseline_names) {
  std::vector<std::pair<std::string, std::string>> phases = {{"initial", kPhaseValidateInitial}};
  for (const std::string& b : baseline_names) phases.emplace_back(b, kPhaseValidateBaselinePrefix + b);
  phases.emplace_back("best", kPhaseValidateBest);
  std::vector<std::pair<std::string, StoredCandidate>> out;
  for (const auto& [name, phase] : phases) {
    const std::vector<StoredCandidate> c = store.Candidates(phase);
    if (!c.empty()) out.emplace_back(name, c.front());
  }
  return out;
}

std::string RunKey(const std::string& scenario, std::uint64_t seed, const std::vector<std::string>& overrides) {
  std::string canonical = scenario + "\n" + std::to_string(seed);
  for (const auto& o : overrides) canonical += "\n" + o;
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(common::DeriveSeed(0, canonical)));
  return hex;
}

}  // namespace waco::tune
