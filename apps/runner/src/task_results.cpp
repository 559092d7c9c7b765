#include "waco/runner/task_results.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace waco::runner {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

fine_localization::TaskGeometry ReferenceGeometry(const sim::Site& site, const std::string& name) {
  const sim::ReferencePoint& rp = site.reference_points.at(name);
  fine_localization::TaskGeometry g;
  g.point_m = rp.point_m;
  g.wall_normal = rp.normal.normalized();
  Eigen::Vector3d t = Eigen::Vector3d::UnitZ().cross(g.wall_normal).normalized();
  if (!rp.lateral_reference.empty()) {
    const Eigen::Vector3d c = site.model.ComponentCentroid(site.model.ComponentIndex(rp.lateral_reference));
    if (t.dot(c - rp.point_m) < 0) t = -t;
  }
  g.lateral_direction = t;
  return g;
}

double LateralReferenceDistance(const sim::Site& site, const std::string& name) {
  const auto it = site.reference_points.find(name);
  if (it == site.reference_points.end() || it->second.lateral_reference.empty()) return 0.0;
  const sim::ReferencePoint& rp = it->second;
  const fine_localization::TaskGeometry g = ReferenceGeometry(site, name);
  const auto box = site.model.ComponentBounds(site.model.ComponentIndex(rp.lateral_reference));
  // The face toward the point along the lateral direction.
  double best = 1e300;
  for (const Eigen::Vector3d& corner : {box.min(), box.max()})
    best = std::min(best, std::abs((corner - rp.point_m).dot(g.lateral_direction)));
  return best;
}

bool InMarkWindow(const sim::DotEvent& dot, const manager::MarkRecord& m) {
  return dot.t_s >= m.t_start_s - 1e-9 && dot.t_s <= m.t_press_end_s + 1e-9;
}

const sim::DotEvent* DotOfMark(const std::vector<sim::DotEvent>& dots, const manager::MarkRecord& m) {
  for (const auto& d : dots)
    if (InMarkWindow(d, m)) return &d;
  return nullptr;
}

json MarkResult(const manager::MarkRecord& m, const sim::DotEvent* dot, const fine_localization::TaskGeometry& g,
                const json& meta) {
  json t = meta;
  t["id"] = m.id;
  t["commanded_xyz_m"] = Vec(m.commanded_m);
  t["ok"] = m.ok;
  if (dot && m.ok) {
    const Eigen::Vector3d e = dot->p_building_m - m.commanded_m;
    const double lat = e.dot(g.lateral_direction.normalized()), vert = e.z(), nrm = e.dot(g.wall_normal);
    t["executed_xyz_m"] = Vec(dot->p_building_m);
    t["executed_component"] = dot->component;
    t["lateral_error_mm"] = 1000 * lat;
    t["vertical_error_mm"] = 1000 * vert;
    t["normal_error_mm"] = 1000 * nrm;
    t["abs_error_mm"] = 1000 * std::hypot(lat, vert);
  } else {
    t["executed_xyz_m"] = nullptr;
    t["abs_error_mm"] = nullptr;
    t["failure"] = m.ok ? "no dot on the wall (the marker never pressed)" : m.failure;
  }
  return t;
}

json HalJson(const fine_localization::HalResult& h, const Eigen::Vector3d& p_initial_m, const Eigen::Vector3d& p_truth_m) {
  int used = 0, outliers = 0;
  for (const auto& b : h.beams) {
    used += b.used;
    outliers += b.outlier;
  }
  json out = {{"status", fine_localization::ToString(h.status)},
              {"message", h.message},
              {"correction_m", Vec(h.correction_m)},
              {"initial_error_m", (p_initial_m - p_truth_m).norm()},
              {"final_error_m", (h.T_building_base.p - p_truth_m).norm()},
              {"final_error_xyz_m", Vec(h.T_building_base.p - p_truth_m)},
              {"sigma_m", Vec(h.covariance.diagonal().cwiseSqrt())},
              {"min_information", h.min_information},
              {"beams", h.beams.size()},
              {"beams_used", used},
              {"outliers", outliers},
              {"plane_iterations", h.plane_iterations}};
  json beams = json::array();
  for (const auto& b : h.beams)
    beams.push_back({{"sensor", b.sensor}, {"pose", b.pose_index}, {"used", b.used}, {"outlier", b.outlier},
                     {"component", b.component}, {"residual_mm", 1000 * b.residual_m}, {"weight", b.weight}});
  out["beam_results"] = beams;
  out["used_prior"] = h.used_prior;
  json surfaces = json::array();
  for (const auto& s : h.surfaces)
    surfaces.push_back({{"component", s.component}, {"normal", Vec(s.normal)}, {"offset_mm", 1000 * s.offset_m},
                        {"tolerance_mm", 1000 * s.tolerance_m}, {"beams", s.beams}});
  out["surfaces"] = surfaces;
  return out;
}

int SummarizeTasks(const json& tasks, const sim::Site& site, json& results) {
  // Per (group, location): mean absolute error and mean pairwise relative error
  // of the dots, as the paper's Table I.
  std::map<std::pair<std::string, std::string>, std::vector<Eigen::Vector2d>> by_key;
  std::map<std::pair<std::string, std::string>, double> distance;
  for (const auto& t : tasks) {
    const std::pair<std::string, std::string> key{t.value("group", ""), t.value("location", "")};
    if (!distance.count(key))
      distance[key] = t.contains("lateral_reference_distance_m") ? t["lateral_reference_distance_m"].get<double>()
                                                                 : LateralReferenceDistance(site, key.second);
    if (!t["abs_error_mm"].is_null())
      by_key[key].push_back(Eigen::Vector2d(t["lateral_error_mm"].get<double>(), t["vertical_error_mm"].get<double>()));
  }
  json summary = json::array();
  for (const auto& [key, errs] : by_key) {
    double abs_sum = 0, rel_sum = 0;
    int pairs = 0;
    for (std::size_t i = 0; i < errs.size(); ++i) {
      abs_sum += errs[i].norm();
      for (std::size_t j = i + 1; j < errs.size(); ++j, ++pairs) rel_sum += (errs[i] - errs[j]).norm();
    }
    summary.push_back({{"group", key.first},
                       {"location", key.second},
                       {"dots", errs.size()},
                       {"lateral_reference_distance_m", distance[key]},
                       {"mean_abs_error_mm", abs_sum / errs.size()},
                       {"mean_rel_error_mm", pairs ? rel_sum / pairs : 0.0}});
  }
  // Per group: how the error depends on the lateral reference distance (the
  // paper's Table I trend) and its worst location, so a check can assert both.
  json groups = json::object();
  for (const auto& row : summary) {
    json& g = groups[row["group"].get<std::string>()];
    g["by_distance"].push_back({{"location", row["location"]},
                                {"lateral_reference_distance_m", row["lateral_reference_distance_m"]},
                                {"mean_abs_error_mm", row["mean_abs_error_mm"]},
                                {"mean_rel_error_mm", row["mean_rel_error_mm"]}});
  }
  for (auto& [name, g] : groups.items()) {
    auto& rows = g["by_distance"];
    std::sort(rows.begin(), rows.end(), [](const json& a, const json& b) {
      return a["lateral_reference_distance_m"].get<double>() < b["lateral_reference_distance_m"].get<double>();
    });
    bool grows = rows.size() > 1;
    double worst = 0, worst_rel = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      worst = std::max(worst, rows[i]["mean_abs_error_mm"].get<double>());
      worst_rel = std::max(worst_rel, rows[i]["mean_rel_error_mm"].get<double>());
      if (i > 0 && rows[i]["mean_abs_error_mm"].get<double>() <= rows[i - 1]["mean_abs_error_mm"].get<double>())
        grows = false;
    }
    g["grows_with_distance"] = grows;
    g["max_mean_abs_error_mm"] = worst;
    g["max_mean_rel_error_mm"] = worst_rel;
  }
  int commanded = 0, placed = 0;
  for (const auto& t : tasks) {
    ++commanded;
    placed += !t["abs_error_mm"].is_null();
  }
  results["summary"] = summary;
  results["summary_by_group"] = groups;
  results["dots_commanded"] = commanded;
  results["dots_placed"] = placed;
  return commanded - placed;
}

}  // namespace waco::runner
