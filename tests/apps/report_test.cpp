// The run report: a self-contained HTML page with the paper's Table I beside the
// twin's figures and one SVG per plot; a malformed results.json is an error that
// names file and field and leaves an existing report untouched.

#include "waco/runner/report.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace waco::runner {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string Dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/report_test_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void Write(const std::string& path, const std::string& body) { std::ofstream(path, std::ios::binary) << body; }

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

json Dot(const std::string& group, const std::string& loc, int k, double lat, double vert) {
  return {{"id", group + "/" + loc + "/" + std::to_string(k)},
          {"group", group},
          {"location", loc},
          {"commanded_xyz_m", {loc == "A" ? 1.7 + 0.05 * k : 4.0 + 0.05 * k, loc == "A" ? 0.0 : 8.0, 1.0}},
          {"executed_xyz_m", {1.7, 0.0, 1.0}},
          {"abs_error_mm", std::hypot(lat, vert)},
          {"lateral_error_mm", lat},
          {"vertical_error_mm", vert},
          {"normal_error_mm", 0.1},
          {"lateral_reference_distance_m", loc == "A" ? 1.7 : 4.0},
          {"ok", true}};
}

// Two groups at locations A and C, one dot that was never placed.
json Results() {
  json tasks = json::array();
  for (const char* g : {"hal", "no_hal"})
    for (const char* loc : {"A", "C"})
      for (int k = 0; k < 3; ++k) tasks.push_back(Dot(g, loc, k, 1.0 + k, -0.5 * k));
  json missing = Dot("hal", "C", 3, 0, 0);
  missing["executed_xyz_m"] = nullptr;
  missing["abs_error_mm"] = nullptr;
  missing.erase("lateral_error_mm");
  missing.erase("vertical_error_mm");
  missing.erase("normal_error_mm");
  missing["ok"] = false;
  missing["failure"] = "HAL did not converge";
  tasks.push_back(missing);
  json summary = json::array();
  for (const char* g : {"hal", "no_hal"})
    for (const char* loc : {"A", "C"})
      summary.push_back({{"group", g},
                         {"location", loc},
                         {"dots", 3},
                         {"lateral_reference_distance_m", std::string(loc) == "A" ? 1.7 : 4.0},
                         {"mean_abs_error_mm", 2.31},
                         {"mean_rel_error_mm", 1.49}});
  return {{"scenario", "report_unit"},
          {"status", "dots_missing"},
          {"seed", 3},
          {"sim_time_s", 120.5},
          {"wall_time_s", 6.0},
          {"real_time_factor", 20.08},
          {"tasks", tasks},
          {"summary", summary},
          {"summary_by_group", {{"hal", {{"grows_with_distance", false}}}, {"no_hal", {{"grows_with_distance", true}}}}},
          {"task_status", {{{"id", "hal_A"}, {"type", "mark"}, {"status", "done"}, {"location", "A"}},
                           {{"id", "hal_C"}, {"type", "mark"}, {"status", "failed"}, {"reason", "one dot <missing>"}}}},
          {"navigation", {{"goals", 2}, {"collisions", 0}, {"planning_time_ms", {{"median", 5.0}, {"p99", 9.0}, {"max", 9.5}}}}},
          {"mpc", {{"solve_time_ms", {{"median", 3.0}, {"p99", 4.0}, {"max", 5.0}}}, {"final_ee_error_m", 0.0004}}},
          {"estimator", {{"position_rmse_m", 0.012}, {"yaw_rmse_deg", 0.3}, {"max_position_error_m", 0.04}}},
          {"events", {{{"t_s", 1.5}, {"what", "task hal_A started"}}}},
          {"paths", {{{"label", "to A"}, {"xy_m", {{0, 0}, {1, 0.5}, {1.7, 0.9}}}}}},
          {"site", {{"walls", {{0, 0, 6, 0}, {6, 0, 6, 8}}}}}};
}

TEST(Report, ShowsPaperTableBesideTwinAndOneSvgPerPlot) {
  const std::string dir = Dir("ok");
  Write(dir + "/results.json", Results().dump(1));
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // The paper's Table I values (mean abs A/B/C, mean rel A/B/C, distances).
  for (const char* v : {">7.0<", ">32.9<", ">26.1<", ">3.3<", ">3.8<", ">5.9<", ">1.7<", ">11.5<", ">4.0<"})
    EXPECT_NE(html.find(v), std::string::npos) << v;
  // Twin figures beside them, one table per group.
  EXPECT_NE(html.find("<b>2.3</b>"), std::string::npos);
  EXPECT_NE(html.find("Twin: hal"), std::string::npos);
  EXPECT_NE(html.find("Twin: no_hal"), std::string::npos);
  // SVGs: distance plot 1 + per group (abs box, rel box, 2 scatter panels) 2*4 + plan view 1.
  EXPECT_EQ(Count(html, "<svg"), 10u);
  EXPECT_EQ(Count(html, "<svg"), Count(html, "</svg>"));
  EXPECT_NE(html.find("Absolute error per location"), std::string::npos);
  EXPECT_NE(html.find("Relative error per location"), std::string::npos);
  EXPECT_NE(html.find("Location A (n=3)"), std::string::npos);
  EXPECT_NE(html.find("Location C (n=3)"), std::string::npos);
  EXPECT_NE(html.find("Plan view of the site"), std::string::npos);
  // The missing dot, the header and the escaped failure reason.
  EXPECT_NE(html.find("no dot</span> HAL did not converge"), std::string::npos);
  EXPECT_NE(html.find("report_unit"), std::string::npos);
  EXPECT_NE(html.find("badge warn\">dots_missing"), std::string::npos);
  EXPECT_NE(html.find("one dot &lt;missing&gt;"), std::string::npos);
  EXPECT_NE(html.find("20.1&#215;"), std::string::npos);
  // Self-contained: no external stylesheet, script or picture.
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find(">nan"), std::string::npos);
  EXPECT_EQ(html.find("NaN"), std::string::npos);
  // No temporary file left behind.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_TRUE(e.path().filename() == "results.json" || e.path().filename() == "report.html") << e.path();
}

TEST(Report, EmbedsRendersAsDataUris) {
  const std::string dir = Dir("img");
  json r = Results();
  r["images"] = {{{"file", "task_A.png"}, {"caption", "Location A after marking"}}};
  Write(dir + "/results.json", r.dump());
  Write(dir + "/task_A.png", std::string("\x89PNG\r\n\x1a\n", 8) + "abc");
  Write(dir + "/extra.png", std::string("\x89PNG\r\n\x1a\n", 8));
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgphYmM=\""), std::string::npos);
  EXPECT_NE(html.find("Location A after marking"), std::string::npos);
  EXPECT_NE(html.find("extra.png"), std::string::npos);  // unlisted pictures are shown too
}

// Only PNG files inside the run directory are embedded: a path out of it, an
// absolute path, a symlink out of it, another kind of file, a FIFO and a file
// without the PNG signature are left out with a note naming them, never read.
TEST(Report, EmbedsOnlyPngFilesInsideTheRunDirectory) {
  const std::string dir = Dir("img_refused");
  const std::string outside = Dir("img_refused_outside") + "/secret.png";
  Write(outside, std::string("\x89PNG\r\n\x1a\n", 8) + "SECRET");
  fs::create_symlink(outside, dir + "/link.png");
  ASSERT_EQ(::mkfifo((dir + "/f.png").c_str(), 0600), 0);  // reading it would block the report
  Write(dir + "/x.txt", "text");
  Write(dir + "/plain.png", "not a png");
  Write(dir + "/ok.png", std::string("\x89PNG\r\n\x1a\n", 8) + "abc");
  json r = Results();
  r["images"] = {"../../etc/passwd", "/etc/passwd", "x.txt", "f.png", "link.png", "plain.png", "ok.png"};
  r["site"]["plan_image"] = "../../etc/passwd";
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  EXPECT_EQ(Count(html, "src=\"data:"), 1u) << "only ok.png is embedded";
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgphYmM=\""), std::string::npos);
  for (const char* note : {"../../etc/passwd left out: a .. component", "/etc/passwd left out: an absolute path",
                           "x.txt left out: not a .png file", "f.png left out: cannot open: is a named pipe (FIFO), not a regular file",
                           "link.png left out: resolves outside the run directory",
                           "plain.png left out: no PNG signature"})
    EXPECT_NE(html.find(note), std::string::npos) << note;
  EXPECT_NE(html.find("Plan image: <span class=\"na\">../../etc/passwd left out"), std::string::npos);
}

// results.json nested 100,000 levels deep is refused before parsing (no stack
// overflow), naming the file, the place and the limit; brackets inside strings
// do not count. A FIFO in place of results.json is refused without blocking.
TEST(Report, RefusesDeeplyNestedResultsWithoutACrash) {
  const std::string dir = Dir("deep");
  const std::string file = dir + "/results.json";
  Write(file, std::string(100000, '[') + std::string(100000, ']'));
  try {
    WriteReport(dir);
    ADD_FAILURE() << "no error for a 100,000-deep results.json";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file + ": line 1, byte 128: JSON nested deeper than 128 levels"), std::string::npos) << what;
    EXPECT_LT(what.size(), 400u) << what;
  }
  EXPECT_FALSE(fs::exists(dir + "/report.html"));

  json r = Results();
  r["scenario"] = std::string(1000, '[') + "\"{";
  Write(file, r.dump());
  EXPECT_NO_THROW(WriteReport(dir));

  fs::remove(file);
  ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0);
  try {
    WriteReport(dir);
    ADD_FAILURE() << "no error for a FIFO as results.json";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file + ": cannot open: is a named pipe (FIFO), not a regular file"), std::string::npos) << e.what();
  }
}

// HAL's surface offsets (fused with the estimator) become a table per location
// and surface; a mean beyond the tolerance is marked; HAL runs without a prior
// add nothing.
TEST(Report, AHilRunShowsTheExecutorTheLinksAndADeviceStop) {
  const std::string dir = Dir("hil");
  json r = Results();
  r["robot"] = "hil";
  r["realtime"] = {{"deadline_miss_ratio", 0.0073},
                   {"cycle_ms", {{"p50", 0.03}, {"p99", 0.52}, {"max", 194.0}}},
                   {"components", {{"manager", {{"cycles", 11000}}}}},
                   {"links", {{"lidar", {{"frames", 83227}, {"gaps", 0}}}}}};
  r["device_stop"] = {{"reason", "lidar stale: no valid VLP-16 data packet for 0.207 s"}, {"t_s", 20.17}};
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  EXPECT_NE(html.find("Over the wire (hil)"), std::string::npos);
  EXPECT_NE(html.find("deadline miss ratio"), std::string::npos);
  EXPECT_NE(html.find("links \xC2\xB7 lidar \xC2\xB7 frames</th><td>83227"), std::string::npos);
  EXPECT_NE(html.find("lidar stale"), std::string::npos);
  EXPECT_EQ(html.find("components"), std::string::npos) << "the per-component tables stay in results.json";
  // A lockstep run has no such section.
  const std::string sim_dir = Dir("sim_run");
  Write(sim_dir + "/results.json", Results().dump());
  WriteReport(sim_dir);
  EXPECT_EQ(Read(sim_dir + "/report.html").find("Over the wire"), std::string::npos);
}

TEST(Report, ListsTheSurfaceOffsetsHalFound) {
  const std::string dir = Dir("deviations");
  json r = Results();
  auto hal = [](bool prior, double floor_mm) {
    return json{{"status", "converged"},
                {"used_prior", prior},
                {"surfaces", {{{"component", "floor_C"}, {"offset_mm", floor_mm}, {"tolerance_mm", 5.0}, {"beams", 6}},
                              {{"component", "wall_C"}, {"offset_mm", 0.3}, {"tolerance_mm", 3.0}, {"beams", 6}}}}};
  };
  r["task_status"] = {{{"id", "run0/C"}, {"location", "C"}, {"status", "done"}, {"hal", hal(true, 6.0)}},
                      {{"id", "run1/C"}, {"location", "C"}, {"status", "done"}, {"hal", hal(true, 5.0)}},
                      {{"id", "run2/A"}, {"location", "A"}, {"status", "done"}, {"hal", hal(false, 0.0)}}};
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  ASSERT_NE(html.find("As-built deviations found by HAL"), std::string::npos);
  EXPECT_NE(html.find("<td>C</td><td>floor_C</td><td class=\"n\">2</td><td class=\"n badt\">5.5</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>C</td><td>wall_C</td><td class=\"n\">2</td><td class=\"n\">0.3</td>"), std::string::npos)
      << "within its tolerance: not marked";
  EXPECT_EQ(html.find("<td>A</td><td>floor_C</td>"), std::string::npos) << "no prior at A: nothing to report";

  r["task_status"][0]["hal"]["surfaces"][0]["offset_mm"] = "six";
  Write(dir + "/results.json", r.dump());
  try {
    WriteReport(dir);
    FAIL() << "a malformed offset must be an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("task_status[0].hal.surfaces[0].offset_mm"), std::string::npos) << e.what();
  }
}

// A profile (results.json `profile`, ms per simulated second): tick.manager holds
// mpc.solve, so its own (self) time is 6 of its 26 ms; icp.align runs on the
// worker while the lockstep loop waits for it (wait.icp). The keys are in an
// order other than the wall times'.
json Profile() {
  auto component = [](const char* thread, double wall, double self, double cpu) {
    return json{{"thread", thread}, {"calls", 1205}, {"wall_ms_per_sim_s", wall}, {"self_wall_ms_per_sim_s", self},
                {"cpu_ms_per_sim_s", cpu}, {"mean_wall_us", 180.5}, {"cpu_samples", 75}};
  };
  auto part = [](const char* name, double self) { return json{{"component", name}, {"self_wall_ms_per_sim_s", self}}; };
  return {{"enabled", true},
          {"cpu_sample_every", 16},
          {"sim_time_s", 120.5},
          {"wall_time_s", 6.0},
          {"components",
           {{"icp.align", component("worker", 24.0, 24.0, 23.0)},
            {"mpc.solve", component("lockstep", 20.0, 20.0, 19.5)},
            {"physics.mj_step", component("lockstep", 12.0, 12.0, 11.0)},
            {"tick.manager", component("lockstep", 26.0, 6.0, 25.0)},
            {"wait.icp", component("lockstep", 3.0, 3.0, 0.1)}}},
          {"threads",
           {{"lockstep", {{"cpu_ms_per_sim_s", 45.31}, {"in_sections_ms_per_sim_s", 41.0}}},
            {"worker", {{"cpu_ms_per_sim_s", 23.5}, {"in_sections_ms_per_sim_s", 24.0}}}}},
          {"critical_path",
           {{"thread", "lockstep"},
            {"wall_ms_per_sim_s", 50.0},
            {"in_sections_ms_per_sim_s", 41.0},
            {"waiting_ms_per_sim_s", 3.0},
            {"outside_sections_ms_per_sim_s", 9.0},
            {"parts",
             {part("mpc.solve", 20.0), part("physics.mj_step", 12.0), part("tick.manager", 6.0), part("wait.icp", 3.0)}}}},
          {"overhead",
           {{"scopes", 90000}, {"cpu_samples", 5600}, {"scope_ns", 60.0}, {"wall_clock_read_ns", 25.0},
            {"cpu_clock_read_ns", 900.0}, {"estimated_ms", 25.2}, {"share_of_wall_time", 0.0042}}}};
}

// The text between `from` and the next `to` in `text` (empty when `from` is not there).
std::string Between(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t a = text.find(from);
  if (a == std::string::npos) return "";
  const std::size_t b = text.find(to, a);
  return text.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

// The widths of the solid bars of a bar chart, in row order.
std::vector<double> SolidBarWidths(const std::string& svg) {
  std::vector<double> widths;
  const std::regex solid("width=\"([0-9.]+)\" height=\"12.0\" fill=\"#[0-9a-f]{6}\"/>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), solid); it != std::sregex_iterator(); ++it)
    widths.push_back(std::stod((*it)[1]));
  return widths;
}

TEST(Report, ShowsTheProfileAsBarsOfSelfTimeByWallTime) {
  const std::string dir = Dir("profile");
  json r = Results();
  r["profile"] = Profile();
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  ASSERT_NE(html.find("<h2 id=\"profile\">Profile</h2>"), std::string::npos);
  EXPECT_LT(html.find("id=\"figures\""), html.find("id=\"profile\""));
  EXPECT_LT(html.find("id=\"profile\""), html.find("id=\"tasks\""));
  EXPECT_EQ(Count(html, "<svg"), 11u) << "the ten plots of Results() and the profile's bar chart";
  // One row per component, by inclusive wall time, largest first.
  const std::string chart = Between(html, "aria-label=\"Time per simulated second", "</svg>");
  ASSERT_FALSE(chart.empty());
  const std::vector<std::string> order = {"tick.manager", "icp.align", "mpc.solve", "physics.mj_step", "wait.icp"};
  for (std::size_t i = 0; i + 1 < order.size(); ++i) {
    const std::size_t here = chart.find(">" + order[i] + "<"), next = chart.find(">" + order[i + 1] + "<");
    ASSERT_NE(here, std::string::npos) << order[i];
    ASSERT_NE(next, std::string::npos) << order[i + 1];
    EXPECT_LT(here, next) << order[i] << " before " << order[i + 1];
  }
  // The solid bars are the self times (6, 24, 20, 12, 3 ms), so a thread's add up.
  const std::vector<double> widths = SolidBarWidths(chart);
  ASSERT_EQ(widths.size(), order.size());
  EXPECT_NEAR(widths[1] / widths[0], 24.0 / 6.0, 0.05);
  EXPECT_NEAR(widths[3] / widths[4], 12.0 / 3.0, 0.05);
  // The value labels: self time, the inclusive wall time where sections nest, CPU time.
  EXPECT_NE(chart.find(">6.00 (incl. 26.0) \xC2\xB7 CPU 25.0<"), std::string::npos);
  EXPECT_NE(chart.find(">24.0 \xC2\xB7 CPU 23.0<"), std::string::npos);
  EXPECT_NE(chart.find("<title>icp.align on worker: 1205 calls, mean 180.5 \xC2\xB5s</title>"), std::string::npos);
  const std::string section = Between(html, "id=\"profile\"", "id=\"tasks\"");
  EXPECT_NE(section.find("lockstep</td><td class=\"n\">45.3</td><td class=\"n\">41.0</td>"), std::string::npos);
  EXPECT_NE(section.find("Critical path: the lockstep thread"), std::string::npos);
  EXPECT_NE(section.find("waiting (wait.*) [ms/s]</th><td class=\"n\">3.00</td>"), std::string::npos);
  EXPECT_NE(section.find("outside sections [ms/s]</th><td class=\"n\">9.00</td>"), std::string::npos);
  EXPECT_NE(section.find("<td>mpc.solve</td><td class=\"n\">20.0</td><td class=\"n\">40.0%</td>"), std::string::npos);
  EXPECT_NE(section.find("real-time factor</th><td>20.1&#215;"), std::string::npos);
  EXPECT_NE(section.find("profile overhead (of wall time)</th><td>0.42%</td>"), std::string::npos);
  EXPECT_EQ(section.find("Above the budget"), std::string::npos) << "0.42% is within the profile's 1%";

  // Above the 1% budget: marked. Past eight parts, the rest of the critical path is one row.
  r["profile"]["overhead"]["share_of_wall_time"] = 0.0114;
  for (int i = 0; i < 6; ++i) r["profile"]["critical_path"]["parts"].push_back({{"self_wall_ms_per_sim_s", 0.5}});
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string over = Read(dir + "/report.html");
  EXPECT_NE(over.find("<tr class=\"bad\"><th>profile overhead (of wall time)</th><td>1.14%"), std::string::npos);
  EXPECT_NE(over.find("<td class=\"k\">2 more</td><td class=\"n\">1.00</td><td class=\"n\">2.0%</td>"),
            std::string::npos);
}

TEST(Report, AResultsFileWithoutAProfileHasNoProfileSection) {
  const std::string dir = Dir("no_profile");
  json r = Results();
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  EXPECT_EQ(Read(dir + "/report.html").find("id=\"profile\""), std::string::npos);
  r["profile"] = nullptr;
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  EXPECT_EQ(Read(dir + "/report.html").find("id=\"profile\""), std::string::npos);
  r["profile"] = {{"enabled", false}, {"components", json::object()}};
  Write(dir + "/results.json", r.dump());
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  EXPECT_NE(html.find("The profile was switched off for this run"), std::string::npos);
  EXPECT_EQ(html.find("Time per simulated second"), std::string::npos);
}

TEST(Report, AProfileFieldOfTheWrongTypeIsAnErrorNamingIt) {
  const std::string dir = Dir("bad_profile");
  auto error_of = [&](const json& profile) -> std::string {
    json r = Results();
    r["profile"] = profile;
    Write(dir + "/results.json", r.dump());
    try {
      WriteReport(dir);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  json p = Profile();
  p["components"]["icp.align"]["wall_ms_per_sim_s"] = "slow";
  std::string e = error_of(p);
  EXPECT_NE(e.find("field 'profile.components[\"icp.align\"].wall_ms_per_sim_s': expected a number"), std::string::npos)
      << e;
  p = Profile();
  p["critical_path"]["parts"][1] = 12.0;
  e = error_of(p);
  EXPECT_NE(e.find("field 'profile.critical_path.parts[1]': expected an object"), std::string::npos) << e;
  p = Profile();
  p["overhead"]["share_of_wall_time"] = true;
  e = error_of(p);
  EXPECT_NE(e.find("field 'profile.overhead.share_of_wall_time'"), std::string::npos) << e;
  p = Profile();
  p["threads"] = json::array();
  e = error_of(p);
  EXPECT_NE(e.find("field 'profile.threads': expected an object"), std::string::npos) << e;
  e = error_of(5);
  EXPECT_NE(e.find("field 'profile': expected an object"), std::string::npos) << e;
}

TEST(Report, AbsentPartsAreNotInThisRun) {
  const std::string dir = Dir("empty");
  Write(dir + "/results.json", R"({"scenario": "bare", "status": "ok"})");
  WriteReport(dir);
  const std::string html = Read(dir + "/report.html");
  EXPECT_NE(html.find(">32.9<"), std::string::npos);  // the paper's table is always there
  EXPECT_GE(Count(html, "not in this run"), 6u);
  EXPECT_NE(html.find("badge ok\">ok"), std::string::npos);
}

TEST(Report, MalformedResultsThrowNamingFileAndKeepThePreviousReport) {
  const std::string dir = Dir("bad");
  const std::string file = dir + "/results.json";
  Write(dir + "/report.html", "PREVIOUS REPORT");
  auto error_of = [&](const std::string& body) -> std::string {
    Write(file, body);
    try {
      WriteReport(dir);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of("{\"scenario\": \"x\", \"tasks\": [");
  EXPECT_NE(e.find(file), std::string::npos) << e;
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;

  json r = Results();
  r["tasks"][2]["abs_error_mm"] = "big";
  e = error_of(r.dump());
  EXPECT_NE(e.find(file), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[2].abs_error_mm"), std::string::npos) << e;

  r = Results();
  r["summary"] = 5;
  e = error_of(r.dump());
  EXPECT_NE(e.find("field 'summary'"), std::string::npos) << e;

  e = error_of("[1, 2]");
  EXPECT_NE(e.find("top level"), std::string::npos) << e;

  EXPECT_EQ(Read(dir + "/report.html"), "PREVIOUS REPORT");
  fs::remove(file);
  try {
    WriteReport(dir);
    ADD_FAILURE() << "no error for a missing results.json";
  } catch (const std::runtime_error& ex) {
    EXPECT_NE(std::string(ex.what()).find(file), std::string::npos) << ex.what();
  }
  EXPECT_EQ(Read(dir + "/report.html"), "PREVIOUS REPORT");
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_EQ(entry.path().filename(), "report.html");
}

TEST(Report, PaperTableMatchesThePaper) {
  const auto& t = PaperTableI();
  ASSERT_EQ(t.size(), 3u);
  EXPECT_STREQ(t[0].location, "A");
  EXPECT_DOUBLE_EQ(t[0].mean_abs_error_mm, 7.0);
  EXPECT_DOUBLE_EQ(t[1].mean_abs_error_mm, 32.9);
  EXPECT_DOUBLE_EQ(t[2].mean_abs_error_mm, 26.1);
  EXPECT_DOUBLE_EQ(t[0].mean_rel_error_mm, 3.3);
  EXPECT_DOUBLE_EQ(t[1].mean_rel_error_mm, 3.8);
  EXPECT_DOUBLE_EQ(t[2].mean_rel_error_mm, 5.9);
  EXPECT_DOUBLE_EQ(t[0].lateral_reference_distance_m, 1.7);
  EXPECT_DOUBLE_EQ(t[1].lateral_reference_distance_m, 11.5);
  EXPECT_DOUBLE_EQ(t[2].lateral_reference_distance_m, 4.0);
}

}  // namespace
}  // namespace waco::runner
