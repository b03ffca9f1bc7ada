// Gait table: the speed model on a grid (JSON, CSV), policies read back from it, gnuplot files.
#include "learn/gait_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "lib/io.h"
#include "lib/math.h"

namespace gaitlab {
namespace {

constexpr const char* kFormat = "gaitlab-gait-table";
constexpr int kVersion = 1;
constexpr double kOnGrid = 1e-9;  // m/s: a speed this close to a grid speed takes its row
constexpr int kNumLearnedWcpg = 5;
const char* const kGainNames[6] = {"kp_haa", "kp_hfe", "kp_kfe", "kd_haa", "kd_hfe", "kd_kfe"};
const char* const kTrunkNames[4] = {"kp_roll", "kd_roll", "kp_pitch", "kd_pitch"};

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

const PhaseScheduledGain& Gain(const GainPolicy& g, int k) { return k < 3 ? g.kp[k] : g.kd[k - 3]; }

// Mean and sd of the six scheduled gains over `phases`; sd from the weights' sd (`weight_sd`:
// 6N values, Flatten() order), assuming independent weights.
Json Profiles(const GainPolicy& gains, const std::vector<double>& weight_sd, const std::vector<double>& phases) {
  const int n = gains.n_bases();
  std::vector<double> a(n);
  Json out = Json::object();
  for (int k = 0; k < 6; ++k) {
    std::vector<double> mean, sd;
    for (double phi : phases) {
      mean.push_back(Gain(gains, k).Evaluate(phi));
      if (weight_sd.empty()) continue;
      Gain(gains, k).Activations(phi, a.data());
      double var = 0;
      for (int i = 0; i < n; ++i) var += a[i] * a[i] * weight_sd[k * n + i] * weight_sd[k * n + i];
      sd.push_back(std::sqrt(var));
    }
    if (weight_sd.empty()) {
      out[kGainNames[k]] = mean;
    } else {
      out[kGainNames[k]] = Json{{"phase", phases}, {"mean", mean}, {"sd", sd}};
    }
  }
  return out;
}

std::vector<double> ProfilePhases(int samples) {
  std::vector<double> phases;
  for (int i = 0; i < samples; ++i) phases.push_back(kTwoPi * i / samples);
  return phases;
}

// ---- reading a table back ----

struct TableReader {
  std::string source;
  const Json& At(const Json& j, const std::string& key, const std::string& where) const {
    Require(j.is_object() && j.contains(key), source + ": " + where + "." + key + " is missing");
    return j.at(key);
  }
  double Number(const Json& j, const std::string& where) const {
    Require(j.is_number() && std::isfinite(j.get<double>()), source + ": " + where + " must be a finite number");
    return j.get<double>();
  }
  double Mean(const Json& row, const std::string& set, const std::string& name, const std::string& where) const {
    return Number(At(At(At(row, set, where), name, where + "." + set), "mean", where + "." + set + "." + name),
                  where + "." + set + "." + name + ".mean");
  }
};

// The regressed values of one row, SpeedParameterNames() order.
std::vector<double> RowValues(const TableReader& r, const Json& row, int n_bases, const std::string& where) {
  std::vector<double> v;
  for (const char* name : {"H", "L", "d", "f", "V"}) v.push_back(r.Mean(row, "wcpg", name, where));
  for (const char* name : kGainNames) {
    const Json& m = r.At(r.At(r.At(row, "gains", where), name, where + ".gains"), "mean",
                         where + ".gains." + name);
    Require(m.is_array() && static_cast<int>(m.size()) == n_bases,
            r.source + ": " + where + ".gains." + name + ".mean must list " + std::to_string(n_bases) + " weights");
    for (size_t i = 0; i < m.size(); ++i) {
      v.push_back(r.Number(m[i], where + ".gains." + name + ".mean[" + std::to_string(i) + "]"));
    }
  }
  for (const char* name : kTrunkNames) v.push_back(r.Mean(row, "gains", name, where));
  return v;
}

}  // namespace

std::vector<double> GaitTableSpeeds(const SpeedModelOptions& options) {
  RequireValid(options, "invalid SpeedModelOptions");
  const int n = static_cast<int>(std::floor((options.grid_max - options.grid_min) / options.grid_step + 1e-9)) + 1;
  std::vector<double> speeds;
  for (int k = 0; k < n; ++k) speeds.push_back(std::round((options.grid_min + k * options.grid_step) * 1e9) / 1e9);
  return speeds;
}

Json GaitTableJson(const SpeedModel& model) {
  const std::vector<double> speeds = GaitTableSpeeds(model.options());
  const std::vector<double> phases = ProfilePhases(model.options().phase_samples);
  const int n = model.n_bases();
  Json rows = Json::array();
  for (double s : speeds) {
    const SpeedPrediction p = model.PredictDetail(s);
    Json wcpg = Json::object();
    for (int k = 0; k < kNumLearnedWcpg; ++k) {
      wcpg[model.ParameterNames()[k]] = Json{{"mean", p.mean[k]}, {"sd", p.sd[k]}};
    }
    Json gains = Json::object();
    for (int g = 0; g < 6; ++g) {
      const auto b = kNumLearnedWcpg + g * n;
      gains[kGainNames[g]] = Json{{"mean", std::vector<double>(p.mean.begin() + b, p.mean.begin() + b + n)},
                                  {"sd", std::vector<double>(p.sd.begin() + b, p.sd.begin() + b + n)}};
    }
    for (int t = 0; t < 4; ++t) {
      const int k = kNumLearnedWcpg + 6 * n + t;
      gains[kTrunkNames[t]] = Json{{"mean", p.mean[k]}, {"sd", p.sd[k]}};
    }
    const std::vector<double> weight_sd(p.sd.begin() + kNumLearnedWcpg, p.sd.begin() + kNumLearnedWcpg + 6 * n);
    rows.push_back(Json{{"speed", s},
                        {"extrapolated", p.extrapolated},
                        {"clamped", p.clamped},
                        {"wcpg", wcpg},
                        {"gains", gains},
                        {"profiles", Profiles(p.policy.gains, weight_sd, phases)}});
  }
  Json learned = Json::array();
  for (size_t i = 0; i < model.speeds().size(); ++i) {
    const TrotPolicy policy = model.MakePolicy(model.training_values()[i]);
    learned.push_back(Json{{"speed", model.speeds()[i]},
                           {"source", model.sources()[i]},
                           {"values", model.training_values()[i]},
                           {"profiles", Profiles(policy.gains, {}, phases)}});
  }
  return Json{{"format", kFormat},
              {"version", kVersion},
              {"speeds", speeds},
              {"learned_speeds", model.speeds()},
              {"parameters", model.ParameterNames()},
              {"fixed", Json{{"wcpg", model.fixed_wcpg()}, {"n_bases", n}, {"intersection", model.intersection()}}},
              {"profile_phase", phases},
              {"rows", rows},
              {"learned", learned}};
}

std::string GaitTableCsv(const SpeedModel& model) {
  std::ostringstream out;
  out.precision(10);
  out << "speed,extrapolated";
  for (const std::string& name : model.ParameterNames()) out << "," << name << "," << name << "_sd";
  out << ",clamped\n";
  for (double s : GaitTableSpeeds(model.options())) {
    const SpeedPrediction p = model.PredictDetail(s);
    out << s << "," << (p.extrapolated ? 1 : 0);
    for (size_t k = 0; k < p.mean.size(); ++k) out << "," << p.mean[k] << "," << p.sd[k];
    out << ",";
    for (size_t c = 0; c < p.clamped.size(); ++c) out << (c ? ";" : "") << p.clamped[c];
    out << "\n";
  }
  return out.str();
}

void WriteGaitTable(const SpeedModel& model, const std::string& json_path, const std::string& csv_path) {
  if (!json_path.empty()) WriteFileAtomic(json_path, GaitTableJson(model).dump(1) + "\n");
  if (!csv_path.empty()) WriteFileAtomic(csv_path, GaitTableCsv(model));
}

TrotPolicy PolicyFromTable(const Json& table, double speed, const std::string& source) {
  const TableReader r{source};
  try {
    Require(table.is_object() && table.value("format", "") == std::string(kFormat),
            source + ": not a gait table (format '" + kFormat + "')");
    Require(r.At(table, "version", "table") == kVersion, source + ": gait table version " +
                                                            r.At(table, "version", "table").dump() + " is not supported");
    const Json& fixed = r.At(table, "fixed", "table");
    const Json& nb = r.At(fixed, "n_bases", "table.fixed");
    Require(nb.is_number_integer() && nb.get<int>() >= 2, source + ": table.fixed.n_bases must be an integer >= 2");
    const int n_bases = nb.get<int>();
    const double intersection = r.Number(r.At(fixed, "intersection", "table.fixed"), "table.fixed.intersection");
    const Json& rows = r.At(table, "rows", "table");
    Require(rows.is_array() && !rows.empty(), source + ": table.rows must be a non-empty list");
    std::vector<double> speeds;
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string where = "rows[" + std::to_string(i) + "]";
      speeds.push_back(r.Number(r.At(rows[i], "speed", where), where + ".speed"));
      Require(i == 0 || speeds[i] > speeds[i - 1], source + ": table speeds must be ascending (" + where + ")");
    }
    Require(std::isfinite(speed) && speed >= speeds.front() - kOnGrid && speed <= speeds.back() + kOnGrid,
            source + ": speed " + Num(speed) + " m/s is outside the gait table's grid [" + Num(speeds.front()) + ", " +
                Num(speeds.back()) + "] m/s");
    size_t hi = std::lower_bound(speeds.begin(), speeds.end(), speed) - speeds.begin();
    std::vector<double> values;
    auto row_values = [&](size_t i) { return RowValues(r, rows[i], n_bases, "rows[" + std::to_string(i) + "]"); };
    if (hi < speeds.size() && speeds[hi] - speed <= kOnGrid) {
      values = row_values(hi);
    } else if (hi > 0 && speed - speeds[hi - 1] <= kOnGrid) {
      values = row_values(hi - 1);
    } else {
      const std::vector<double> a = row_values(hi - 1), b = row_values(hi);
      const double t = (speed - speeds[hi - 1]) / (speeds[hi] - speeds[hi - 1]);
      for (size_t k = 0; k < a.size(); ++k) values.push_back(a[k] + t * (b[k] - a[k]));
    }
    return PolicyFromValues(values, r.At(fixed, "wcpg", "table.fixed"), n_bases, intersection, source);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": " + e.what());
  }
}

TrotPolicy PolicyFromTable(const std::string& path, double speed) {
  Json j;
  try {
    j = Json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": " + e.what());
  }
  return PolicyFromTable(j, speed, path);
}

// ---- gnuplot ----

std::string WriteGaitTablePlotFiles(const Json& table, const std::string& dir) {
  Require(table.is_object() && table.value("format", "") == std::string(kFormat), "not a gait table (format '" +
                                                                                       std::string(kFormat) + "')");
  MakeDirectories(dir);
  const Json& rows = table.at("rows");
  const Json& learned = table.at("learned");
  const std::vector<std::string> wcpg = {"H", "L", "d", "f", "V"};

  // (a) KFE stiffness over normalised phase x speed; the period is closed at phase 1.
  std::ostringstream surface, learned_kfe, wcpg_dat, learned_wcpg, liftoff;
  for (const Json& row : rows) {
    const double s = row.at("speed").get<double>();
    const Json& prof = row.at("profiles").at("kp_kfe");
    const std::vector<double> phase = prof.at("phase").get<std::vector<double>>();
    const std::vector<double> mean = prof.at("mean").get<std::vector<double>>();
    for (size_t i = 0; i <= phase.size(); ++i) {
      const size_t k = i % phase.size();
      surface << (i == phase.size() ? 1.0 : phase[k] / kTwoPi) << " " << s << " " << mean[k] << "\n";
    }
    surface << "\n";
    liftoff << row.at("wcpg").at("d").at("mean").get<double>() << " " << s << "\n";
    wcpg_dat << s;
    for (const std::string& p : wcpg) {
      wcpg_dat << " " << row.at("wcpg").at(p).at("mean").get<double>() << " " << row.at("wcpg").at(p).at("sd").get<double>();
    }
    wcpg_dat << " " << (row.at("extrapolated").get<bool>() ? 1 : 0) << "\n";
  }
  const std::vector<double> phase = table.at("profile_phase").get<std::vector<double>>();
  for (const Json& l : learned) {
    const double s = l.at("speed").get<double>();
    const std::vector<double> kfe = l.at("profiles").at("kp_kfe").get<std::vector<double>>();
    for (size_t i = 0; i <= phase.size(); ++i) {
      const size_t k = i % phase.size();
      learned_kfe << (i == phase.size() ? 1.0 : phase[k] / kTwoPi) << " " << s << " " << kfe[k] << "\n";
    }
    learned_kfe << "\n\n";
    const std::vector<double> v = l.at("values").get<std::vector<double>>();
    learned_wcpg << s;
    for (int k = 0; k < kNumLearnedWcpg; ++k) learned_wcpg << " " << v[k];
    learned_wcpg << "\n";
  }
  WriteFileAtomic(dir + "/kp_kfe_surface.dat", surface.str());
  WriteFileAtomic(dir + "/kp_kfe_learned.dat", learned_kfe.str());
  WriteFileAtomic(dir + "/liftoff.dat", liftoff.str());
  WriteFileAtomic(dir + "/wcpg.dat", "# speed H H_sd L L_sd d d_sd f f_sd V V_sd extrapolated\n" + wcpg_dat.str());
  WriteFileAtomic(dir + "/wcpg_learned.dat", "# speed H L d f V\n" + learned_wcpg.str());

  const std::vector<double> ls = table.at("learned_speeds").get<std::vector<double>>();
  std::ostringstream gp;
  gp << "# gnuplot script written by gaitlab fit --plots; run `gnuplot gait_table.gp` in this folder.\n"
     << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1100,800 font ',11' } "
        "else { set terminal png size 1100,800 }\n"
     << "vmin = " << ls.front() << "; vmax = " << ls.back() << "\n"
     << "set palette defined (0 '#30123b', 1 '#4686fb', 2 '#1ae4b6', 3 '#a2fc3c', 4 '#fabb39', 5 '#e4460a', 6 '#7a0403')\n"
     << "\n# (a) KFE stiffness over phase and speed (cf. Pontón et al. 2014, Fig. 6)\n"
     << "set output 'kp_kfe_surface.png'\n"
     << "set multiplot layout 1,2 title 'KFE stiffness K_P over gait phase and speed: GP mean, learned policies in "
        "black'\n"
     << "set xrange [0:1]\nset yrange [" << table.at("speeds").front().get<double>() << ":"
     << table.at("speeds").back().get<double>() << "]\n"
     << "set xlabel 'phase (0 = touch-down)'\nset ylabel 'speed (m/s)'\n"
     << "set zlabel 'K_P KFE (Nm/rad)' rotate parallel\nset ticslevel 0\nset view 58,32\n"
     << "set pm3d at s\nset grid\nunset key\nunset colorbox\n"
     << "splot 'kp_kfe_surface.dat' u 1:2:3 with pm3d, 'kp_kfe_learned.dat' u 1:2:3 with lines lw 3 lc rgb 'black'\n"
     << "set colorbox\nset cblabel 'K_P KFE (Nm/rad)'\nset xlabel 'normalised phase (0 = touch-down)'\n"
     << "set title 'black: learned speeds; dashed: lift-off (phase = d); pale: extrapolated' font ',10'\n"
     << "set key bottom right box opaque\n"
     << "set object 1 rect from graph 0, graph 0 to graph 1, first vmin fc rgb '#ffffff' fs transparent solid 0.45 "
        "noborder front\n"
     << "set object 2 rect from graph 0, first vmax to graph 1, graph 1 fc rgb '#ffffff' fs transparent solid 0.45 "
        "noborder front\n"
     << "plot 'kp_kfe_surface.dat' u 1:2:3 with image notitle, "
        "'kp_kfe_learned.dat' u 1:2 with lines lw 2 lc rgb 'black' title 'learned', "
        "'liftoff.dat' u 1:2 with lines dt 2 lw 2 lc rgb 'black' title 'lift-off'\n"
     << "unset multiplot\nunset object 1\nunset object 2\nunset title\nunset pm3d\nunset key\nunset cblabel\n"
     << "set xrange [*:*]\nset yrange [*:*]\n"
     << "\n# (b) WCPG parameters over speed: GP mean +- 2 sd and the learned values\n"
     << "set output 'wcpg_vs_speed.png'\nset grid\nset xrange [" << table.at("speeds").front().get<double>() << ":"
     << table.at("speeds").back().get<double>() << "]\n"
     << "set multiplot layout 3,2 title 'WCPG parameters over speed: GP mean, +-2 sd band, learned policies (dots); "
        "dashed = learned range'\n";
  const char* labels[] = {"H (m)", "L (m)", "d", "f (Hz)", "V (m/s)"};
  for (int k = 0; k < kNumLearnedWcpg; ++k) {
    const int m = 2 + 2 * k, sd = m + 1;
    // The key goes in the corner a monotone trend leaves free: top left if rising, top right if falling.
    const double first = rows.front().at("wcpg").at(wcpg[k]).at("mean").get<double>();
    const double last = rows.back().at("wcpg").at(wcpg[k]).at("mean").get<double>();
    gp << "set xlabel 'speed (m/s)'\nset ylabel '" << labels[k] << "'\nset key "
       << (last >= first ? "top left" : "top right") << " box opaque\n"
       << "set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'\n"
       << "set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'\n"
       << "plot 'wcpg.dat' u 1:($" << m << "-2*$" << sd << "):($" << m << "+2*$" << sd
       << ") with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:" << m
       << " with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:" << k + 2
       << " with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'\n";
  }
  gp << "unset multiplot\nunset arrow 1\nunset arrow 2\n";
  const std::string script = dir + "/gait_table.gp";
  WriteFileAtomic(script, gp.str());
  return script;
}

}  // namespace gaitlab
