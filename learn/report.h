// The HTML report of a learning run (`learn`, and each speed and the whole of `table`): the 3-D
// replay page (learn/replay.h) of the learned policy's validation run, with the run's PNG plots
// (learning curves with each term, impedance profiles, the speed surface), its figures and links
// in the side panel. One self-contained file beside the PNGs.
#pragma once

#include <string>
#include <vector>

#include "learn/trot_learner.h"
#include "lib/json.h"

namespace gaitlab {

struct ReportContent {
  std::string title;
  std::vector<std::string> images;  ///< PNG files to embed (those that do not exist are skipped)
  /// Tables, each (caption, rows): a row is name -> value, or name -> {column -> value}.
  std::vector<std::pair<std::string, Json>> tables;
  std::vector<std::pair<std::string, std::string>> links;  ///< (text, relative href)
};

/// Writes `file`: the replay of `policy`'s validation run by `learner` (TrotLearner::ValidationRun;
/// a 10 s run when the learner's `validate` is 0) with `content` beside it. Returns false, writing
/// nothing, when this build has no three.js (ReplayPagesAvailable()).
bool WriteReport(const std::string& file, const TrotLearner& learner, const TrotPolicy& policy,
                 const ReportContent& content);

/// A learning run's files in `dir`: WriteLearnOutputs (policy, curves, learn.json, plots), then
/// `dir`/report.html of the learned policy with LearnReportContent under `title`; the report's
/// validation run records on a second thread while the plots are drawn. Returns whether the
/// report was written (as WriteReport) and, in *pngs where given, the plots written.
bool WriteLearnRun(const std::string& dir, const TrotLearner& learner, const LearnResult& r,
                   const std::string& robot_name, const std::string& title,
                   std::vector<std::string>* pngs = nullptr);

/// A learning run's content: its cost terms at the first and last update and the validation
/// figures of the learned and the initial policy, with the run's PNGs.
ReportContent LearnReportContent(const LearnResult& r, const std::vector<std::string>& pngs, const std::string& title);

/// HTML text with &, <, >, " escaped.
std::string HtmlEscape(const std::string& text);

}  // namespace gaitlab
