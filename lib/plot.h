// Plots: gnuplot scripts shipped as files (scripts/plots/*.gp) that read the CSV/data files the
// library wrote.  Plots are optional: a missing or failing gnuplot is reported, never an error,
// and the data files stay for plotting later.
#pragma once

#include <map>
#include <string>

namespace gaitlab {

/// The folder of the shipped plot scripts: $GAITLAB_PLOTS if set, else the source tree's
/// scripts/plots.
std::string PlotScriptDir();

/// Runs the shipped script `script` (a file name in PlotScriptDir()) in `dir`, where its data
/// files are, with gnuplot variables `vars` (name -> gnuplot expression, e.g. {"duty", "0.62"},
/// {"updates", "'0 10 20'"}) and the string variable `outdir`, which the script must use for
/// every `set output outdir.'/name.png'`.  Outputs are written into a temporary folder inside
/// `dir` and renamed into `dir` only when gnuplot succeeded, so a failure or a full disk never
/// leaves a truncated PNG (the previous one stays).  gnuplot's messages go to
/// dir/<script>.log.  Returns "ok", "gnuplot not found" or "gnuplot failed (see <log>)"; prints
/// a warning on stderr unless "ok".
std::string RunPlotScript(const std::string& script, const std::string& dir,
                          const std::map<std::string, std::string>& vars = {});

}  // namespace gaitlab
