#include "postprocess/report/cohort_report.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/csv_writer.hpp"
#include "common/io/hdf5_file.hpp"
#include "common/io/xml_escape.hpp"
#include "postprocess/cohort/statistics.hpp"
#include "postprocess/report/svg_plot.hpp"
#include "valvesim/version.hpp"

namespace valvesim::postprocess {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};

std::string number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

struct Loaded {
  nlohmann::json json;
  std::string id;
};

}  // namespace

const std::vector<std::string>& default_cohort_metrics() {
  static const std::vector<std::string> m = {
      "goa_max",           "opening_time_90", "aspect_ratio_at_full_opening",
      "peak_jet_velocity", "peak_flow_rate",  "reynolds_jet_at_full_opening",
      "mean_subiterations"};
  return m;
}

int write_cohort_report(const fs::path& output, const std::string& name,
                        std::vector<CohortPatient> patients,
                        const std::vector<std::string>& metrics) {
  // Each patient's metrics.json.
  std::vector<Loaded> loaded(patients.size());
  int with_report = 0;
  for (std::size_t i = 0; i < patients.size(); ++i) {
    CohortPatient& p = patients[i];
    loaded[i].id = p.folder.filename().string();
    const fs::path file = p.folder / "report" / "metrics.json";
    if (p.status != "ok") continue;
    if (!fs::exists(file)) {
      p.status = "failed";
      p.reason = "no report/metrics.json (run `valvesim run " + p.folder.string() + "`)";
      continue;
    }
    try {
      std::ifstream in(file);
      loaded[i].json = nlohmann::json::parse(in);
      loaded[i].id = loaded[i].json["patient"].value("id", loaded[i].id);
      ++with_report;
    } catch (const std::exception& e) {
      p.status = "failed";
      p.reason = file.string() + " cannot be read: " + e.what();
    }
  }
  auto value = [&](std::size_t i, const std::string& metric) {
    if (patients[i].status != "ok") return kNaN;
    const auto& s = loaded[i].json["summary"];
    return s.contains(metric) && s[metric].is_number() ? s[metric].get<double>() : kNaN;
  };
  std::vector<std::string> groups;
  for (const CohortPatient& p : patients) {
    if (std::find(groups.begin(), groups.end(), p.group) == groups.end()) groups.push_back(p.group);
  }

  io::StagedFolder staged(output);
  const fs::path& out = staged.staging();

  // cohort.csv: one row per patient.
  std::string csv = "patient,group,folder,status,reason";
  for (const std::string& m : metrics) csv += "," + io::csv_field(m);
  csv += "\n";
  for (std::size_t i = 0; i < patients.size(); ++i) {
    csv += io::csv_field(loaded[i].id) + "," + io::csv_field(patients[i].group) + "," +
           io::csv_field(patients[i].folder.string()) + "," + patients[i].status + "," +
           io::csv_field(patients[i].reason);
    for (const std::string& m : metrics) csv += "," + number(value(i, m));
    csv += "\n";
  }
  io::write_text_atomic(out / "cohort.csv", csv);

  // Per metric and group: the summary; between the first two groups: Mann-Whitney U.
  struct MetricStats {
    std::vector<GroupSummary> groups;
    bool tested = false;
    MannWhitney test{};
  };
  std::map<std::string, MetricStats> stats;
  for (const std::string& m : metrics) {
    MetricStats& st = stats[m];
    std::vector<std::vector<double>> by_group(groups.size());
    for (std::size_t i = 0; i < patients.size(); ++i) {
      const auto g = std::find(groups.begin(), groups.end(), patients[i].group) - groups.begin();
      by_group[static_cast<std::size_t>(g)].push_back(value(i, m));
    }
    for (const auto& v : by_group) st.groups.push_back(summarise(v));
    if (groups.size() == 2) {
      try {
        st.test = mann_whitney_u(by_group[0], by_group[1]);
        st.tested = true;
      } catch (const std::invalid_argument&) {
      }
    }
  }

  {
    io::Hdf5File h5 = io::Hdf5File::create(out / "cohort.h5");
    h5.write_attribute("/", "format", "valvesim cohort 1");
    h5.write_attribute("/", "software", std::string("valvesim ") + kVersion);
    h5.write_attribute("/", "name", name);
    h5.create_group("/patients");
    std::vector<std::int32_t> ok;
    std::string ids, group_of;
    for (std::size_t i = 0; i < patients.size(); ++i) {
      ok.push_back(patients[i].status == "ok" ? 1 : 0);
      ids += (i ? "\n" : "") + loaded[i].id;
      group_of += (i ? "\n" : "") + patients[i].group;
    }
    h5.write("/patients/ok", ok);
    h5.write_attribute("/patients", "ids", ids);
    h5.write_attribute("/patients", "groups", group_of);
    for (const std::string& m : metrics) {
      std::vector<double> v;
      for (std::size_t i = 0; i < patients.size(); ++i) v.push_back(value(i, m));
      h5.write("/metrics/" + m, v);
      const MetricStats& st = stats[m];
      for (std::size_t g = 0; g < groups.size(); ++g) {
        const std::string at = "/groups/" + groups[g] + "/" + m;
        const GroupSummary& s = st.groups[g];
        h5.write(at, std::vector<double>{static_cast<double>(s.n), s.mean, s.mean_ci.lo,
                                         s.mean_ci.hi, s.median, s.median_ci.lo, s.median_ci.hi,
                                         s.q1, s.q3, s.min, s.max});
        h5.write_attribute(at, "columns",
                           "n, mean, mean_ci_lo, mean_ci_hi, median, median_ci_lo, median_ci_hi, "
                           "q1, q3, min, max");
      }
      if (st.tested) {
        const std::string at = "/tests/" + m;
        h5.write(at, std::vector<double>{st.test.u1, st.test.p_value, st.test.rank_biserial,
                                         st.test.superiority, st.test.hodges_lehmann});
        h5.write_attribute(at, "columns",
                           "U (first group), p (two-sided), rank-biserial r, P(first > second), "
                           "Hodges-Lehmann shift (first - second)");
        h5.write_attribute(at, "groups", groups[0] + " vs " + groups[1]);
      }
    }
    h5.close();
  }

  // cohort.html.
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>valvesim cohort " +
      io::xml_escape(name) +
      "</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
      "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px}"
      "svg{margin:4px}</style></head><body>\n<h1>Cohort " +
      io::xml_escape(name) + "</h1>\n<p>valvesim " + kVersion + "; " +
      std::to_string(patients.size()) + " patients, " + std::to_string(with_report) +
      " with a report. Metric definitions: docs/report.md; statistics: docs/metrics.md "
      "(cohort statistics).</p>\n<h2>Patients</h2>\n<table><tr><th>patient</th><th>group</th>"
      "<th>status</th>";
  for (const std::string& m : metrics) html += "<th>" + io::xml_escape(m) + "</th>";
  html += "</tr>\n";
  for (std::size_t i = 0; i < patients.size(); ++i) {
    html += "<tr><td>" + io::xml_escape(loaded[i].id) + "</td><td>" +
            io::xml_escape(patients[i].group) + "</td><td>" +
            io::xml_escape(patients[i].status == "ok" ? "ok" : "failed: " + patients[i].reason) +
            "</td>";
    for (const std::string& m : metrics) html += "<td>" + number(value(i, m)) + "</td>";
    html += "</tr>\n";
  }
  html += "</table>\n<h2>Group comparison</h2>\n";
  for (const std::string& m : metrics) {
    const MetricStats& st = stats[m];
    html += "<h3>" + io::xml_escape(m) + "</h3>\n";
    BoxPlotSpec box;
    box.title = m;
    box.y_label = m;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      BoxGroup bg;
      bg.label = groups[g] + " (n = " + std::to_string(st.groups[g].n) + ")";
      bg.colour = kColours[g % 5];
      for (std::size_t i = 0; i < patients.size(); ++i) {
        if (patients[i].group == groups[g]) bg.values.push_back(value(i, m));
      }
      box.groups.push_back(bg);
    }
    try {
      html += svg_box_plot(box);
    } catch (const std::invalid_argument&) {
      html += "<p>No patient has this value.</p>\n";
    }
    html +=
        "<table><tr><th>group</th><th>n</th><th>mean [95 % CI]</th><th>median [95 % CI]"
        "</th><th>quartiles</th></tr>\n";
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const GroupSummary& s = st.groups[g];
      html += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{} [{}, {}]</td><td>{} [{}, {}]</td><td>{}, "
          "{}</td></tr>\n",
          io::xml_escape(groups[g]), s.n, number(s.mean), number(s.mean_ci.lo),
          number(s.mean_ci.hi), number(s.median), number(s.median_ci.lo), number(s.median_ci.hi),
          number(s.q1), number(s.q3));
    }
    html += "</table>\n";
    if (st.tested) {
      html += fmt::format(
          "<p>Mann-Whitney U ({} vs {}): U = {}, p = {} ({}), rank-biserial r = {}, "
          "P({} &gt; {}) = {}, Hodges-Lehmann shift {}.</p>\n",
          io::xml_escape(groups[0]), io::xml_escape(groups[1]), number(st.test.u1),
          number(st.test.p_value), st.test.exact ? "exact" : "normal approximation",
          number(st.test.rank_biserial), io::xml_escape(groups[0]), io::xml_escape(groups[1]),
          number(st.test.superiority), number(st.test.hodges_lehmann));
    }
  }
  // Time series overlays: GOA and jet velocity, one colour per group.
  html += "<h2>Time series by group</h2>\n";
  for (const auto& [series_group, key, title, unit] : std::vector<std::array<std::string, 4>>{
           {"solid", "goa", "Geometric orifice area", "cm^2"},
           {"fluid", "jet_peak_velocity", "Peak jet velocity", "m/s"}}) {
    PlotSpec spec;
    spec.title = title;
    spec.x_label = "time [ms]";
    spec.y_label = title + " [" + unit + "]";
    for (std::size_t i = 0; i < patients.size(); ++i) {
      if (patients[i].status != "ok") continue;
      const auto& s = loaded[i].json["series"][series_group];
      if (!s.contains(key) || !s.contains("time_s")) continue;
      PlotSeries ps;
      const auto g = std::find(groups.begin(), groups.end(), patients[i].group) - groups.begin();
      ps.label = loaded[i].id + " (" + patients[i].group + ")";
      ps.colour = kColours[g % 5];
      for (const auto& t : s["time_s"]) ps.x.push_back(t.get<double>() * 1e3);
      for (const auto& v : s[key]["values"]) ps.y.push_back(v.is_number() ? v.get<double>() : kNaN);
      if (ps.x.size() == ps.y.size()) spec.series.push_back(ps);
    }
    try {
      html += svg_line_plot(spec);
    } catch (const std::invalid_argument&) {
      html += "<p>" + io::xml_escape(title) + ": no patient has this series.</p>\n";
    }
  }
  html += "</body></html>\n";
  io::write_text_atomic(out / "cohort.html", html);
  staged.commit();
  return with_report;
}

}  // namespace valvesim::postprocess
