// Gait table: the speed model on a grid (JSON, CSV), policies read back from it, gnuplot files.
#include "learn/gait_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "lib/format.h"
#include "lib/io.h"
#include "lib/json.h"
#include "lib/math.h"
#include "lib/plot.h"

namespace gaitlab {
namespace {

constexpr const char* kFormat = "gaitlab-gait-table";
constexpr int kVersion = 1;
constexpr double kOnGrid = 1e-9;  // m/s: a speed this close to a grid speed takes its row
constexpr int kNumLearnedWcpg = 5;
const char* const kGainNames[6] = {"kp_haa", "kp_hfe", "kp_kfe", "kd_haa", "kd_hfe", "kd_kfe"};
const char* const kTrunkNames[4] = {"kp_roll", "kd_roll", "kp_pitch", "kd_pitch"};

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

// The regressed values of one row, SpeedParameterNames() order; `where` names the row ("FILE: rows[i]").
std::vector<double> RowValues(const Json& row, int n_bases, const std::string& where) {
  std::vector<double> v;
  const Json& wcpg = JsonField(row, "wcpg", where);
  for (const char* name : {"H", "L", "d", "f", "V"}) {
    v.push_back(JsonNumber(JsonField(wcpg, name, where + ".wcpg"), "mean", where + ".wcpg." + name));
  }
  const Json& gains = JsonField(row, "gains", where);
  for (const char* name : kGainNames) {
    const std::string at = where + ".gains." + name;
    const std::vector<double> m = JsonNumbers(JsonField(gains, name, where + ".gains"), "mean", at, n_bases);
    Require(static_cast<int>(m.size()) == n_bases, at + ".mean must list " + std::to_string(n_bases) + " weights");
    v.insert(v.end(), m.begin(), m.end());
  }
  for (const char* name : kTrunkNames) {
    v.push_back(JsonNumber(JsonField(gains, name, where + ".gains"), "mean", where + ".gains." + name));
  }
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
  Json models = Json::object();
  for (size_t k = 0; k < model.ParameterNames().size(); ++k)
    models[model.ParameterNames()[k]] = SpeedModelKindName(model.parameter_model(static_cast<int>(k)));
  return Json{{"format", kFormat},
              {"version", kVersion},
              {"speeds", speeds},
              {"learned_speeds", model.speeds()},
              {"sd", "of a newly learned policy at that speed: the model's uncertainty plus the learning noise"},
              {"models", models},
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
  const std::string where = source + ": table";
  try {
    Require(table.is_object() && table.value("format", "") == std::string(kFormat),
            source + ": not a gait table (format '" + kFormat + "')");
    Require(JsonField(table, "version", where) == kVersion, source + ": gait table version " +
                                                              JsonField(table, "version", where).dump() +
                                                              " is not supported");
    const Json& fixed = JsonField(table, "fixed", where);
    const int n_bases = JsonInt(fixed, "n_bases", where + ".fixed", 2, kMaxSpeedModelBases);
    const double intersection = JsonNumber(fixed, "intersection", where + ".fixed");
    const Json& rows = JsonField(table, "rows", where);
    Require(rows.is_array() && !rows.empty(), where + ".rows must be a non-empty list");
    Require(rows.size() <= kMaxGaitTableRows, where + ".rows lists " + std::to_string(rows.size()) +
                                                  " rows, at most " + std::to_string(kMaxGaitTableRows) + " allowed");
    std::vector<double> speeds;
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string row = "rows[" + std::to_string(i) + "]";
      speeds.push_back(JsonNumber(rows[i], "speed", source + ": " + row));
      Require(i == 0 || speeds[i] > speeds[i - 1], source + ": table speeds must be ascending (" + row + ")");
    }
    Require(std::isfinite(speed) && speed >= speeds.front() - kOnGrid && speed <= speeds.back() + kOnGrid,
            source + ": speed " + FormatNumber(speed) + " m/s is outside the gait table's grid [" +
                FormatNumber(speeds.front()) + ", " + FormatNumber(speeds.back()) + "] m/s");
    size_t hi = std::lower_bound(speeds.begin(), speeds.end(), speed) - speeds.begin();
    std::vector<double> values;
    auto row_values = [&](size_t i) { return RowValues(rows[i], n_bases, source + ": rows[" + std::to_string(i) + "]"); };
    if (hi < speeds.size() && speeds[hi] - speed <= kOnGrid) {
      values = row_values(hi);
    } else if (hi > 0 && speed - speeds[hi - 1] <= kOnGrid) {
      values = row_values(hi - 1);
    } else {
      const std::vector<double> a = row_values(hi - 1), b = row_values(hi);
      const double t = (speed - speeds[hi - 1]) / (speeds[hi] - speeds[hi - 1]);
      for (size_t k = 0; k < a.size(); ++k) values.push_back(a[k] + t * (b[k] - a[k]));
    }
    return PolicyFromValues(values, JsonField(fixed, "wcpg", where + ".fixed"), n_bases, intersection, source);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": " + e.what());
  }
}

TrotPolicy PolicyFromTable(const std::string& path, double speed) {
  const Json j = ReadJsonFile(path);
  return PolicyFromTable(j, speed, path);
}

// ---- gnuplot ----

void WriteGaitTablePlotData(const Json& table, const std::string& dir) {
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

}

std::string PlotGaitTable(const Json& table, const std::string& dir) {
  WriteGaitTablePlotData(table, dir);
  const Json& rows = table.at("rows");
  const std::vector<double> ls = table.at("learned_speeds").get<std::vector<double>>();
  const std::vector<double> grid = table.at("speeds").get<std::vector<double>>();
  // The key goes in the corner a monotone trend leaves free: top left if rising, top right if falling.
  std::string keys;
  for (const char* p : {"H", "L", "d", "f", "V"}) {
    const double first = rows.front().at("wcpg").at(p).at("mean").get<double>();
    const double last = rows.back().at("wcpg").at(p).at("mean").get<double>();
    keys += std::string(keys.empty() ? "" : " ") + (last >= first ? "left" : "right");
  }
  return RunPlotScript("gait_table.gp", dir,
                       {{"vmin", FormatNumber(ls.front())},
                        {"vmax", FormatNumber(ls.back())},
                        {"smin", FormatNumber(grid.front())},
                        {"smax", FormatNumber(grid.back())},
                        {"keys", "'" + keys + "'"}});
}

}  // namespace gaitlab
