#include "learn/report.h"

#include <algorithm>
#include <filesystem>
#include <future>
#include <memory>

#include "learn/replay.h"
#include "lib/cluster.h"
#include "lib/format.h"
#include "lib/io.h"

namespace gaitlab {
namespace {

std::string Cell(const Json& v) {
  if (v.is_number_float()) return FormatNumber(v.get<double>(), 4);
  if (v.is_string()) return HtmlEscape(v.get<std::string>());
  return HtmlEscape(v.dump());
}

std::string FigureTable(const std::string& caption, const Json& figures) {
  if (figures.empty()) return "";
  // Columns: the union of the keys of object-valued rows (in first-seen order); plain rows have one.
  std::vector<std::string> cols;
  for (const auto& [name, v] : figures.items())
    if (v.is_object())
      for (const auto& [c, _] : v.items())
        if (std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
  std::string h = "<table class=\"summary\"><caption>" + HtmlEscape(caption) + "</caption>";
  if (!cols.empty()) {
    h += "<tr><th></th>";
    for (const std::string& c : cols) h += "<th>" + HtmlEscape(c) + "</th>";
    h += "</tr>";
  }
  for (const auto& [name, v] : figures.items()) {
    h += "<tr><td>" + HtmlEscape(name) + "</td>";
    if (v.is_object()) {
      for (const std::string& c : cols) h += "<td>" + (v.contains(c) ? Cell(v.at(c)) : std::string()) + "</td>";
    } else {
      h += "<td>" + Cell(v) + "</td>";
    }
    h += "</tr>";
  }
  return h + "</table>";
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

ReportContent LearnReportContent(const LearnResult& r, const std::vector<std::string>& pngs, const std::string& title) {
  ReportContent c;
  c.title = title;
  c.images = pngs;
  auto terms = [](const TrotCost& t) {
    return Json{{"total", t.total}, {"speed", t.speed}, {"energy", t.energy}, {"torques", t.torques},
                {"pitch_roll", t.pitch_roll}, {"joint_limits", t.joint_limits}, {"fall", t.fall},
                {"control", t.control}};
  };
  if (!r.curve.empty()) {
    Json t = Json::object();
    t["first update"] = terms(r.curve.front().cost);
    t["update " + std::to_string(r.curve.back().update)] = terms(r.curve.back().cost);
    c.tables.emplace_back("Noiseless cost per term (RCF = 1 each)", t);
  }
  auto brief = [](const TrotSummary& s) {
    return Json{{"speed", s.mean_speed}, {"speed error", s.speed_error}, {"CoT", s.cot},
                {"pitch_roll var", s.pitch_roll_var}, {"fell", s.fell}};
  };
  if (r.learned_validation.sim_time > 0) {
    Json t = Json::object();
    t["initial"] = brief(r.initial_validation);
    t["learned"] = brief(r.learned_validation);
    c.tables.emplace_back("Validation runs (" + FormatNumber(r.learned_validation.sim_time, 3) + " s)", t);
  }
  return c;
}

namespace {

// The report's validation run, recorded (no recorder where the page would not be written).
struct ReportRun {
  std::unique_ptr<ReplayRecorder> replay;
  TrotSummary summary;
};

ReportRun RecordReportRun(const TrotLearner& learner, const TrotPolicy& policy) {
  ReportRun run;
  if (!ReplayPagesAvailable() || !IsLeadProcess()) return run;  // MPI workers write nothing
  const double duration = learner.options().validate > 0 ? learner.options().validate : 10.0;
  run.replay = std::make_unique<ReplayRecorder>(learner.model(), learner.plant(), duration);
  run.summary = learner.ValidationRun(policy, run.replay->Observer(), duration);
  return run;
}

bool WriteRecordedReport(const std::string& file, const TrotLearner& learner, ReportRun run,
                         const ReportContent& content) {
  if (!run.replay) return false;
  ReplayRecorder& replay = *run.replay;
  const TrotSummary& s = run.summary;
  std::string html = "<h2>" + HtmlEscape(content.title) + "</h2>";
  for (const auto& [caption, rows] : content.tables) html += FigureTable(caption, rows);
  if (!content.links.empty()) {
    html += "<p>";
    for (const auto& [text, href] : content.links)
      html += "<a href=\"" + HtmlEscape(href) + "\">" + HtmlEscape(text) + "</a> ";
    html += "</p>";
  }
  for (const std::string& png : content.images) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(png, ec)) continue;
    const std::string bytes = ReadFile(png, "plot");
    html += "<figure><img alt=\"" + HtmlEscape(std::filesystem::path(png).filename().string()) +
            "\" src=\"data:image/png;base64," + Base64(bytes.data(), bytes.size()) + "\"><figcaption>" +
            HtmlEscape(std::filesystem::path(png).filename().string()) + "</figcaption></figure>";
  }
  Json summary = SummaryToJson(s);
  summary["speed"] = learner.options().speed;
  replay.SetText(content.title + ": validation run of the learned policy", summary);
  replay.SetReport(html);
  replay.Write(file);
  return true;
}

}  // namespace

bool WriteReport(const std::string& file, const TrotLearner& learner, const TrotPolicy& policy,
                 const ReportContent& content) {
  return WriteRecordedReport(file, learner, RecordReportRun(learner, policy), content);
}

bool WriteLearnRun(const std::string& dir, const TrotLearner& learner, const LearnResult& r,
                   const std::string& robot_name, const std::string& title, std::vector<std::string>* pngs) {
  std::future<ReportRun> recording =
      std::async(std::launch::async, [&learner, &r] { return RecordReportRun(learner, r.policy); });
  const std::vector<std::string> written = WriteLearnOutputs(dir, r, learner.space(), learner.options(), robot_name);
  if (pngs) *pngs = written;
  return WriteRecordedReport(dir + "/report.html", learner, recording.get(), LearnReportContent(r, written, title));
}

}  // namespace gaitlab
