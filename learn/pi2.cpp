#include "learn/pi2.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "lib/format.h"
#include "lib/json.h"
#include "lib/parallel.h"
#include "lib/random.h"

namespace gaitlab {

namespace {

constexpr std::uint32_t kSampleStream = 1;  // stream `a` of the exploration noise
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- bounds

double Reflect(double x, double lo, double hi) {
  if (x >= lo && x <= hi) return x;
  if (std::isfinite(lo) && std::isfinite(hi)) {
    const double width = hi - lo;
    if (width <= 0) return lo;
    double y = std::fmod(x - lo, 2.0 * width);
    if (y < 0) y += 2.0 * width;
    if (y > width) y = 2.0 * width - y;
    return std::clamp(lo + y, lo, hi);
  }
  if (x < lo) return 2.0 * lo - x;  // only `lo` is finite here
  return 2.0 * hi - x;              // only `hi` is finite here
}


// Symmetrises C and bounds its eigenvalues (or diagonal) to [lo^2, hi^2].
Eigen::MatrixXd BoundCovariance(const Eigen::MatrixXd& c_in, double lo, double hi,
                                bool diagonal_only) {
  const double lo2 = lo * lo, hi2 = hi * hi;
  if (diagonal_only) {
    Eigen::VectorXd d = c_in.diagonal().cwiseMax(lo2).cwiseMin(hi2);
    return d.asDiagonal();
  }
  const Eigen::MatrixXd c = 0.5 * (c_in + c_in.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(lo2).cwiseMin(hi2);
  Eigen::MatrixXd out = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
  return 0.5 * (out + out.transpose());
}

// ---- json: the lib/json.h readers, except that bounds and rollout results may hold infinite
// values, written as the strings "inf" / "-inf" (JSON has no infinity); those are read here.

Json VectorToJson(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (int i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) {
      a.push_back(v[i]);
    } else {
      a.push_back(v[i] > 0 ? "inf" : "-inf");
    }
  }
  return a;
}

// A list of numbers where "inf" and "-inf" stand for the infinities.
Eigen::VectorXd VectorWithInfFromJson(const Json& a, const std::string& where) {
  Require(a.is_array(), where + " must be a list of numbers");
  Require(a.size() <= kJsonMaxArray, where + " has too many elements (" + std::to_string(a.size()) + ")");
  Eigen::VectorXd v(static_cast<int>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    const Json& x = a[i];
    if (x.is_number()) {
      v[static_cast<int>(i)] = x.get<double>();
    } else if (x.is_string() && (x == "inf" || x == "-inf")) {
      v[static_cast<int>(i)] = x == "inf" ? kInf : -kInf;
    } else {
      throw Error(where + " must be a list of numbers");
    }
  }
  return v;
}

// The same for a list of rows of one length.
Eigen::MatrixXd MatrixWithInfFromJson(const Json& a, const std::string& where) {
  Require(a.is_array(), where + " must be a list of rows");
  const int rows = static_cast<int>(a.size());
  Eigen::MatrixXd m;
  for (int r = 0; r < rows; ++r) {
    const Eigen::VectorXd row = VectorWithInfFromJson(a[r], where + "[" + std::to_string(r) + "]");
    if (r == 0) m.resize(rows, row.size());
    Require(row.size() == m.cols(), where + " has rows of different lengths");
    m.row(r) = row.transpose();
  }
  return m;
}

Json ResultToJson(const Pi2RolloutCost& r) {
  return Json{{"cost", r.cost},
              {"group_costs", VectorToJson(r.group_costs)},
              {"step_costs", VectorToJson(r.step_costs)},
              {"terminal_cost", r.terminal_cost},
              {"activations", ToJson(r.activations)}};
}

Pi2RolloutCost ResultFromJson(const Json& j, const std::string& where) {
  Pi2RolloutCost r;
  const Json& cost = JsonField(j, "cost", where);
  const Json& terminal = JsonField(j, "terminal_cost", where);
  Require(cost.is_number() && terminal.is_number(), where + " costs must be numbers");
  r.cost = cost.get<double>();
  r.terminal_cost = terminal.get<double>();
  r.step_costs = VectorWithInfFromJson(JsonField(j, "step_costs", where), where + ".step_costs");
  r.activations = MatrixWithInfFromJson(JsonField(j, "activations", where), where + ".activations");
  if (j.contains("group_costs")) r.group_costs = VectorWithInfFromJson(j["group_costs"], where + ".group_costs");
  return r;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Options

bool Pi2Options::IsValid(std::string* why) const {
  if (mode != "episodic" && mode != "time_dependent")
    return Fail(why, "mode must be \"episodic\" or \"time_dependent\" (got \"" + mode + "\")");
  if (rollouts < 2) return Fail(why, "rollouts must be at least 2 (got " + FormatNumber(rollouts) + ")");
  if (reused < 0 || reused > rollouts / 2)
    return Fail(why, "reused must be in [0, rollouts/2] = [0, " + FormatNumber(rollouts / 2) + "] (got " +
                         FormatNumber(reused) + ")");
  if (updates < 0) return Fail(why, "updates must be >= 0 (got " + FormatNumber(updates) + ")");
  if (!(eliteness > 0) || !std::isfinite(eliteness))
    return Fail(why, "eliteness must be > 0 (got " + FormatNumber(eliteness) + ")");
  if (seed < 0) return Fail(why, "seed must be >= 0 (got " + FormatNumber(seed) + ")");
  if (!(initial_stddev > 0) || !std::isfinite(initial_stddev))
    return Fail(why, "initial_stddev must be > 0 (got " + FormatNumber(initial_stddev) + ")");
  if (noise_schedule != "constant" && noise_schedule != "geometric" && noise_schedule != "linear")
    return Fail(why, "noise_schedule must be \"constant\", \"geometric\" or \"linear\" (got \"" +
                         noise_schedule + "\")");
  if (!(noise_decay > 0 && noise_decay <= 1))
    return Fail(why, "noise_decay must be in (0, 1] (got " + FormatNumber(noise_decay) + ")");
  if (!(noise_floor > 0 && noise_floor <= 1))
    return Fail(why, "noise_floor must be in (0, 1] (got " + FormatNumber(noise_floor) + ")");
  if (!(covariance_learning_rate > 0 && covariance_learning_rate <= 1))
    return Fail(why, "covariance_learning_rate must be in (0, 1] (got " +
                         FormatNumber(covariance_learning_rate) + ")");
  if (covariance_per_group && !covariance_adaptation)
    return Fail(why, "covariance_per_group needs covariance_adaptation = true");
  if (!(covariance_min_stddev_ratio > 0) || !std::isfinite(covariance_min_stddev_ratio))
    return Fail(why, "covariance_min_stddev_ratio must be > 0 (got " +
                         FormatNumber(covariance_min_stddev_ratio) + ")");
  if (!(covariance_max_stddev_ratio >= covariance_min_stddev_ratio) ||
      !std::isfinite(covariance_max_stddev_ratio))
    return Fail(why, "covariance_max_stddev_ratio must be finite and >= covariance_min_stddev_ratio (got " +
                         FormatNumber(covariance_max_stddev_ratio) + ")");
  if (bound_handling != "reflect" && bound_handling != "clip")
    return Fail(why, "bound_handling must be \"reflect\" or \"clip\" (got \"" + bound_handling + "\")");
  if (!(control_cost_weight >= 0) || !std::isfinite(control_cost_weight))
    return Fail(why, "control_cost_weight must be >= 0 (got " + FormatNumber(control_cost_weight) + ")");
  return true;
}

// ------------------------------------------------------------------------------------------
// Rollout results and summaries

Pi2RolloutCost Pi2RolloutCost::Episodic(double cost) {
  Pi2RolloutCost r;
  r.cost = cost;
  return r;
}

Pi2RolloutCost Pi2RolloutCost::TimeDependent(Eigen::VectorXd step_costs, double terminal_cost,
                                             Eigen::MatrixXd activations) {
  Pi2RolloutCost r;
  r.step_costs = std::move(step_costs);
  r.terminal_cost = terminal_cost;
  r.activations = std::move(activations);
  return r;
}

std::string Pi2UpdateSummary::BriefReport() const {
  std::ostringstream s;
  s << "update " << update << ": best cost " << best_cost << " (rollout " << best_rollout
    << "), ESS " << effective_sample_size << ", stddev " << stddev << ", " << evaluated_rollouts
    << " evaluated, " << reused_rollouts << " reused, " << failed_rollouts << " failed";
  return s.str();
}

// ------------------------------------------------------------------------------------------
// Building blocks

Eigen::VectorXd Pi2Weights(const Eigen::VectorXd& costs, double eliteness) {
  const int k = static_cast<int>(costs.size());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(k);
  double lo = kInf, hi = -kInf;
  int finite = 0;
  for (int i = 0; i < k; ++i) {
    if (!std::isfinite(costs[i])) continue;
    lo = std::min(lo, costs[i]);
    hi = std::max(hi, costs[i]);
    ++finite;
  }
  if (finite == 0) return w;
  const double range = hi - lo;
  const double noise = 64.0 * std::numeric_limits<double>::epsilon() *
                       std::max(std::abs(lo), std::abs(hi));
  for (int i = 0; i < k; ++i) {
    if (!std::isfinite(costs[i])) continue;
    w[i] = range > noise ? std::exp(-eliteness * (costs[i] - lo) / range) : 1.0;
  }
  return w / w.sum();
}

double EffectiveSampleSize(const Eigen::VectorXd& weights) {
  const double sq = weights.squaredNorm();
  return sq > 0 ? 1.0 / sq : 0.0;
}

Eigen::MatrixXd Pi2Projection(const Eigen::VectorXd& g, const Eigen::MatrixXd& r_inverse) {
  const Eigen::VectorXd rg = r_inverse * g;
  const double d = g.dot(rg);
  if (!(d > 1e-300)) return Eigen::MatrixXd::Zero(g.size(), g.size());
  return rg * g.transpose() / d;
}

Eigen::VectorXd Pi2TemporalAverage(const Eigen::MatrixXd& step_updates,
                                   const Eigen::MatrixXd& activations) {
  Require(step_updates.rows() == activations.rows() && step_updates.cols() == activations.cols(),
          "Pi2TemporalAverage: step updates and activations differ in shape");
  const int n_steps = static_cast<int>(step_updates.rows());
  Eigen::VectorXd num = Eigen::VectorXd::Zero(step_updates.cols());
  Eigen::VectorXd den = Eigen::VectorXd::Zero(step_updates.cols());
  for (int i = 0; i < n_steps; ++i) {
    const Eigen::VectorXd w = static_cast<double>(n_steps - i) * activations.row(i).cwiseAbs().transpose();
    num += w.cwiseProduct(step_updates.row(i).transpose());
    den += w;
  }
  Eigen::VectorXd out(num.size());
  for (int j = 0; j < num.size(); ++j) out[j] = den[j] > 0 ? num[j] / den[j] : 0.0;
  return out;
}

// ------------------------------------------------------------------------------------------
// Optimizer

void ApplyBounds(const Pi2Problem& p, const std::string& mode, Eigen::VectorXd* x) {
  for (int j = 0; j < x->size(); ++j) {
    double& v = (*x)[j];
    v = mode == "clip" ? std::clamp(v, p.lower[j], p.upper[j]) : Reflect(v, p.lower[j], p.upper[j]);
  }
}

int Pi2Problem::num_groups() const {
  return group_of.empty() ? 1 : 1 + *std::max_element(group_of.begin(), group_of.end());
}

bool GroupActive(const Pi2Problem& p, int group, int update) {
  if (!p.group_held.empty() && p.group_held[group]) return false;
  if (!p.group_first_update.empty() && update < p.group_first_update[group]) return false;
  if (p.group_active_updates.empty()) return true;
  const int until = p.group_active_updates[group];
  return until <= 0 || update < until;
}

bool Pi2Optimizer::GroupActive(int group, int update) const { return gaitlab::GroupActive(problem_, group, update); }

int Pi2Optimizer::GroupOf(int j) const { return problem_.group_of.empty() ? 0 : problem_.group_of[j]; }

std::vector<int> Pi2Optimizer::GroupIndices(int group, bool complement) const {
  std::vector<int> idx;
  for (int j = 0; j < dimension(); ++j)
    if ((GroupOf(j) == group) != complement) idx.push_back(j);
  return idx;
}

Pi2Optimizer::Pi2Optimizer(Pi2Problem problem, Pi2Options options)
    : options_(std::move(options)), problem_(std::move(problem)) {
  Init();
  mean_ = problem_.initial_mean;
  const int n = dimension();
  scaled_cov_ = Eigen::MatrixXd::Identity(n, n) * (options_.initial_stddev * options_.initial_stddev);
  PrepareSamples();
}

void Pi2Optimizer::Init() {
  std::string why;
  const bool valid = options_.IsValid(&why);  // before `why` is read below
  Require(valid, "invalid Pi2Options: " + why);
  CompleteProblem(&problem_, options_.mode == "episodic");
}

void CompleteProblem(Pi2Problem* problem, bool groups_allowed) {
  Pi2Problem& p = *problem;
  const int n = static_cast<int>(p.initial_mean.size());
  Require(n >= 1, "invalid Pi2Problem: initial_mean is empty");
  auto name = [&p](int j) {
    return j < static_cast<int>(p.names.size()) ? "'" + p.names[j] + "'" : "#" + std::to_string(j);
  };
  Require(p.names.empty() || static_cast<int>(p.names.size()) == n,
          "invalid Pi2Problem: names has " + std::to_string(p.names.size()) + " entries, expected " +
              std::to_string(n));
  if (p.scale.size() == 0) p.scale = Eigen::VectorXd::Ones(n);
  if (p.lower.size() == 0) p.lower = Eigen::VectorXd::Constant(n, -kInf);
  if (p.upper.size() == 0) p.upper = Eigen::VectorXd::Constant(n, kInf);
  Require(p.scale.size() == n, "invalid Pi2Problem: scale has " + std::to_string(p.scale.size()) +
                                   " entries, expected " + std::to_string(n));
  Require(p.lower.size() == n, "invalid Pi2Problem: lower has " + std::to_string(p.lower.size()) +
                                   " entries, expected " + std::to_string(n));
  Require(p.upper.size() == n, "invalid Pi2Problem: upper has " + std::to_string(p.upper.size()) +
                                   " entries, expected " + std::to_string(n));
  for (int j = 0; j < n; ++j) {
    Require(std::isfinite(p.initial_mean[j]),
            "invalid Pi2Problem: initial_mean of parameter " + name(j) + " is not finite");
    Require(p.scale[j] > 0 && std::isfinite(p.scale[j]),
            "invalid Pi2Problem: scale of parameter " + name(j) + " must be > 0 (got " +
                FormatNumber(p.scale[j]) + ")");
    Require(!std::isnan(p.lower[j]) && !std::isnan(p.upper[j]) && p.lower[j] <= p.upper[j],
            "invalid Pi2Problem: lower > upper for parameter " + name(j));
    Require(p.lower[j] <= p.initial_mean[j] && p.initial_mean[j] <= p.upper[j],
            "invalid Pi2Problem: initial_mean of parameter " + name(j) + " (" +
                FormatNumber(p.initial_mean[j]) + ") is outside [lower, upper]");
  }
  Require(p.group_of.empty() || static_cast<int>(p.group_of.size()) == n,
          "invalid Pi2Problem: group_of has " + std::to_string(p.group_of.size()) + " entries, expected " +
              std::to_string(n));
  for (int j = 0; j < static_cast<int>(p.group_of.size()); ++j)
    Require(p.group_of[j] >= 0, "invalid Pi2Problem: group_of of parameter " + name(j) + " is negative");
  const int n_groups = p.num_groups();
  for (int g = 0; g < n_groups; ++g)
    Require(p.group_of.empty() || std::count(p.group_of.begin(), p.group_of.end(), g) > 0,
            "invalid Pi2Problem: group " + std::to_string(g) + " has no parameters");
  Require(p.group_active_updates.empty() || static_cast<int>(p.group_active_updates.size()) == n_groups,
          "invalid Pi2Problem: group_active_updates has " + std::to_string(p.group_active_updates.size()) +
              " entries, expected one per group (" + std::to_string(n_groups) + ")");
  Require(p.group_held.empty() || static_cast<int>(p.group_held.size()) == n_groups,
          "invalid Pi2Problem: group_held has " + std::to_string(p.group_held.size()) +
              " entries, expected one per group (" + std::to_string(n_groups) + ")");
  Require(p.group_first_update.empty() || static_cast<int>(p.group_first_update.size()) == n_groups,
          "invalid Pi2Problem: group_first_update has " + std::to_string(p.group_first_update.size()) +
              " entries, expected one per group (" + std::to_string(n_groups) + ")");
  for (int f : p.group_first_update) Require(f >= 0, "invalid Pi2Problem: group_first_update must be >= 0");
  Require(p.group_held.empty() || std::count(p.group_held.begin(), p.group_held.end(), false) > 0,
          "invalid Pi2Problem: every group is held: nothing to learn");
  Require(n_groups == 1 || groups_allowed,
          "invalid Pi2Problem: parameter groups need mode \"episodic\"");
  if (p.block_sizes.empty()) p.block_sizes = {n};
  int total = 0;
  for (int b : p.block_sizes) {
    Require(b >= 1, "invalid Pi2Problem: block_sizes must be >= 1");
    total += b;
  }
  Require(total == n, "invalid Pi2Problem: block_sizes sum to " + std::to_string(total) +
                          ", expected " + std::to_string(n));
}

double Pi2Optimizer::ScheduleStddev(int update) const {
  const Pi2Options& o = options_;
  double factor = 1.0;
  if (o.noise_schedule == "geometric") {
    factor = std::pow(o.noise_decay, update);
  } else if (o.noise_schedule == "linear") {
    factor = o.updates > 0 ? 1.0 - static_cast<double>(update) / o.updates : 0.0;
  }
  return o.initial_stddev * std::max(o.noise_floor, factor);
}

Eigen::VectorXd Pi2Optimizer::ControlCostDiagonal() const {
  // R = w diag(1/s^2) of the control cost 1/2 theta^T R theta.
  return options_.control_cost_weight * problem_.scale.cwiseInverse().cwiseAbs2();
}

Eigen::MatrixXd Pi2Optimizer::Covariance() const {
  return problem_.scale.asDiagonal() * scaled_cov_ * problem_.scale.asDiagonal();
}

void Pi2Optimizer::PrepareSamples() {
  const int n = dimension();
  const int k_total = options_.rollouts;
  if (!options_.covariance_adaptation) {
    const double s = ScheduleStddev(update_);
    scaled_cov_ = Eigen::MatrixXd::Identity(n, n) * (s * s);
    if (!problem_.group_first_update.empty())  // each group's schedule counts from its first update
      for (int j = 0; j < n; ++j) {
        const double sj = ScheduleStddev(std::max(0, update_ - problem_.group_first_update[GroupOf(j)]));
        scaled_cov_(j, j) = sj * sj;
      }
  }
  Eigen::LLT<Eigen::MatrixXd> llt(scaled_cov_);
  Require(llt.info() == Eigen::Success, "Pi2Optimizer: exploration covariance is not positive definite");
  const Eigen::MatrixXd factor = problem_.scale.asDiagonal() * Eigen::MatrixXd(llt.matrixL());

  samples_.assign(k_total, Pi2Sample{});
  for (int k = 0; k < k_total; ++k) {
    Pi2Sample& s = samples_[k];
    s.update = update_;
    s.rollout = k;
    if (k < static_cast<int>(elites_.size())) {
      const Elite& e = elites_[k];
      s.theta = e.theta;
      s.reused = true;
      s.origin_update = e.origin_update;
      s.origin_rollout = e.origin_rollout;
      s.needs_evaluation = options_.reevaluate_reused || !e.has_result;
    } else {
      RandomStream rng(static_cast<std::uint64_t>(options_.seed), kSampleStream,
                       static_cast<std::uint32_t>(update_), static_cast<std::uint32_t>(k));
      s.theta = mean_ + factor * rng.NormalVector(n);
      ApplyBounds(problem_, options_.bound_handling, &s.theta);
      s.reused = false;
      s.origin_update = update_;
      s.origin_rollout = k;
      s.needs_evaluation = true;
    }
    // Frozen groups sit at the mean, in fresh and reused samples alike.
    for (int j = 0; j < n; ++j)
      if (!GroupActive(GroupOf(j), update_)) s.theta[j] = mean_[j];
  }
}

std::vector<const Pi2RolloutCost*> Pi2Optimizer::SlotResults(const std::vector<Pi2RolloutCost>& results) const {
  // The result used for each slot: the caller's, or the stored one of a reused sample.
  const int k_total = options_.rollouts;
  Require(static_cast<int>(results.size()) == k_total,
          "Pi2Optimizer::Update: got " + std::to_string(results.size()) + " results for " +
              std::to_string(k_total) + " samples");
  std::vector<const Pi2RolloutCost*> res(k_total);
  for (int k = 0; k < k_total; ++k) {
    res[k] = samples_[k].needs_evaluation ? &results[k] : &elites_[k].result;
  }
  return res;
}

int Pi2Optimizer::StepCount(const std::vector<const Pi2RolloutCost*>& res) const {
  // Time-dependent mode: checks that every rollout has the same steps and basis shape; returns N.
  const int n = dimension();
  int n_steps = 0;
  for (int k = 0; k < static_cast<int>(res.size()); ++k) {
    const Pi2RolloutCost& r = *res[k];
    const std::string where = "Pi2Optimizer::Update: rollout " + std::to_string(k);
    Require(r.step_costs.size() >= 1, where + " has no step costs (time_dependent mode)");
    if (k == 0) n_steps = static_cast<int>(r.step_costs.size());
    Require(r.step_costs.size() == n_steps,
            where + " has " + std::to_string(r.step_costs.size()) + " steps, rollout 0 has " +
                std::to_string(n_steps));
    Require(r.activations.rows() == n_steps && r.activations.cols() == n,
            where + ": activations are " + std::to_string(r.activations.rows()) + "x" +
                std::to_string(r.activations.cols()) + ", expected " + std::to_string(n_steps) +
                "x" + std::to_string(n));
    Require(r.activations.allFinite(), where + ": activations are not finite");
  }
  return n_steps;
}

Pi2Optimizer::Step Pi2Optimizer::EpisodicStep(const std::vector<const Pi2RolloutCost*>& res,
                                              const std::vector<Eigen::VectorXd>& eps) const {
  // Episodic (PI^BB) step: weights from the total costs, per-group mean moves, fresh-sample covariance.
  const int n = dimension();
  const int k_total = options_.rollouts;
  const Eigen::VectorXd& scale = problem_.scale;
  const Eigen::VectorXd r_diag = ControlCostDiagonal();
  const bool control = options_.control_cost_weight > 0;
  Step st(n, k_total);
  for (int k = 0; k < k_total; ++k) {
    st.costs[k] = res[k]->cost;
    if (control) st.costs[k] += 0.5 * samples_[k].theta.dot(r_diag.cwiseProduct(samples_[k].theta));
  }
  st.weights = Pi2Weights(st.costs, options_.eliteness);
  const int n_groups = problem_.num_groups();
  std::vector<Eigen::VectorXd> group_weights;  // per group, P_g (grouped problems)
  if (n_groups == 1) {
    for (int k = 0; k < k_total; ++k) st.delta += st.weights[k] * eps[k];
  } else {
    group_weights.assign(n_groups, Eigen::VectorXd::Zero(k_total));
    for (int g = 0; g < n_groups; ++g) {
      if (!GroupActive(g, update_)) continue;
      Eigen::VectorXd gc(k_total);
      for (int k = 0; k < k_total; ++k) {
        const Pi2RolloutCost& r = *res[k];
        Require(r.group_costs.size() == 0 || r.group_costs.size() == n_groups,
                "Pi2Optimizer::Update: rollout " + std::to_string(k) + " has " +
                    std::to_string(r.group_costs.size()) + " group costs, expected " + std::to_string(n_groups));
        gc[k] = (r.group_costs.size() == 0 ? r.cost : r.group_costs[g]) + (st.costs[k] - r.cost);
      }
      const Eigen::VectorXd wg = Pi2Weights(gc, options_.eliteness);
      group_weights[g] = wg;
      for (int k = 0; k < k_total; ++k)
        for (int j = 0; j < n; ++j)
          if (GroupOf(j) == g) st.delta[j] += wg[k] * eps[k][j];
    }
  }
  // Covariance estimate (scaled units) from the *fresh* samples only, their weights renormalised:
  // a reused elite sits next to the new mean with a large weight and would collapse it.
  if (options_.covariance_per_group && n_groups > 1) {
    st.group_cov_weight = Eigen::VectorXd::Zero(n_groups);
    for (int g = 0; g < n_groups; ++g) {
      if (!GroupActive(g, update_)) continue;
      const std::vector<int> idx = GroupIndices(g);
      const Eigen::VectorXd& wg = group_weights[g];
      for (int k = 0; k < k_total; ++k) {
        if (wg[k] == 0 || samples_[k].reused) continue;
        const Eigen::VectorXd e = eps[k].cwiseQuotient(scale)(idx);
        st.cov_samples(idx, idx) += wg[k] * e * e.transpose();
        st.group_cov_weight[g] += wg[k];
      }
    }
    return st;
  }
  for (int k = 0; k < k_total; ++k) {
    if (st.weights[k] == 0) continue;
    if (samples_[k].reused) continue;
    const Eigen::VectorXd e = eps[k].cwiseQuotient(scale);
    st.cov_samples += st.weights[k] * e * e.transpose();
    st.cov_weight += st.weights[k];
  }
  return st;
}

void Pi2Optimizer::ProjectedNoise(const std::vector<const Pi2RolloutCost*>& res,
                                  const std::vector<Eigen::VectorXd>& eps, int n_steps,
                                  std::vector<Eigen::MatrixXd>* projected, Eigen::MatrixXd* cost_to_go) const {
  // Time-dependent mode: the projected noise M_ik eps_k and the cost-to-go S_ik of every rollout and step.
  const int n = dimension();
  const int k_total = options_.rollouts;
  const Eigen::VectorXd r_diag = ControlCostDiagonal();
  const bool control = options_.control_cost_weight > 0;
  const Eigen::MatrixXd sigma = Covariance();
  const int n_blocks = static_cast<int>(problem_.block_sizes.size());
  projected->assign(k_total, Eigen::MatrixXd::Zero(n_steps, n));
  cost_to_go->resize(n_steps, k_total);
  for (int k = 0; k < k_total; ++k) {
    const Pi2RolloutCost& r = *res[k];
    Eigen::VectorXd control_cost = Eigen::VectorXd::Zero(n_steps);
    for (int i = 0; i < n_steps; ++i) {
      int start = 0;
      for (int b = 0; b < n_blocks; ++b) {
        const int size = problem_.block_sizes[b];
        const Eigen::VectorXd g = r.activations.row(i).segment(start, size).transpose();
        const Eigen::VectorXd sg = sigma.block(start, start, size, size) * g;
        const double d = g.dot(sg);
        if (d > 1e-300) {
          (*projected)[k].row(i).segment(start, size) =
              (sg * (g.dot(eps[k].segment(start, size)) / d)).transpose();
        }
        start += size;
      }
      if (control) {
        const Eigen::VectorXd th = mean_ + (*projected)[k].row(i).transpose();
        control_cost[i] = 0.5 * th.dot(r_diag.cwiseProduct(th));
      }
    }
    // S_i = phi + sum_{j>=i} q_j + sum_{j>=i+1} control_j, accumulated backwards.
    double q_acc = r.terminal_cost, c_acc = 0.0;
    for (int i = n_steps - 1; i >= 0; --i) {
      q_acc += r.step_costs[i];
      (*cost_to_go)(i, k) = q_acc + c_acc;
      c_acc += control_cost[i];
    }
  }
}

Pi2Optimizer::Step Pi2Optimizer::TimeDependentStep(const std::vector<const Pi2RolloutCost*>& res,
                                                   const std::vector<Eigen::VectorXd>& eps, int n_steps) const {
  // Time-dependent (PI2) step: per-step weights and projected updates, averaged over time.
  const int n = dimension();
  const int k_total = options_.rollouts;
  const Eigen::VectorXd& scale = problem_.scale;
  std::vector<Eigen::MatrixXd> projected;
  Eigen::MatrixXd cost_to_go;
  ProjectedNoise(res, eps, n_steps, &projected, &cost_to_go);
  Step st(n, k_total);
  st.step_weights.resize(n_steps, k_total);
  Eigen::MatrixXd step_updates = Eigen::MatrixXd::Zero(n_steps, n);
  Eigen::MatrixXd mean_activation = Eigen::MatrixXd::Zero(n_steps, n);
  for (int i = 0; i < n_steps; ++i) {
    const Eigen::VectorXd p = Pi2Weights(cost_to_go.row(i).transpose(), options_.eliteness);
    st.step_weights.row(i) = p.transpose();
    const double time_weight = static_cast<double>(n_steps - i);
    for (int k = 0; k < k_total; ++k) {
      mean_activation.row(i) += res[k]->activations.row(i).cwiseAbs() / k_total;
      if (p[k] == 0) continue;
      step_updates.row(i) += p[k] * projected[k].row(i);
      if (options_.covariance_adaptation && !samples_[k].reused) {
        const Eigen::VectorXd e = projected[k].row(i).transpose().cwiseQuotient(scale);
        st.cov_samples += (time_weight * p[k]) * e * e.transpose();
        st.cov_weight += time_weight * p[k];
      }
    }
  }
  st.delta = Pi2TemporalAverage(step_updates, mean_activation);
  st.costs = cost_to_go.row(0).transpose();
  st.weights = st.step_weights.row(0).transpose();
  return st;
}

void Pi2Optimizer::ApplyStep(Step* st) {
  // Moves the mean (clipped into the box) and, with adaptation, blends the covariance estimate in.
  if (!(st->weights.sum() > 0)) return;  // every rollout failed: keep mean and covariance
  const int n = dimension();
  mean_ += st->delta;
  for (int j = 0; j < n; ++j) mean_[j] = std::clamp(mean_[j], problem_.lower[j], problem_.upper[j]);
  if (!options_.covariance_adaptation) return;
  // C <- (1 - lr) C + lr estimate, bounded: the whole matrix, or each group's own block (with no
  // correlation across groups).
  const auto blend = [&](const Eigen::MatrixXd& old, const Eigen::MatrixXd& estimate) {
    const double lr = options_.covariance_learning_rate;
    return BoundCovariance((1.0 - lr) * old + lr * estimate,
                           options_.covariance_min_stddev_ratio * options_.initial_stddev,
                           options_.covariance_max_stddev_ratio * options_.initial_stddev,
                           options_.covariance_diagonal_only);
  };
  if (st->group_cov_weight.size() > 0) {
    for (int g = 0; g < st->group_cov_weight.size(); ++g) {
      if (!(st->group_cov_weight[g] > 0)) continue;
      const std::vector<int> idx = GroupIndices(g), other = GroupIndices(g, /*complement=*/true);
      scaled_cov_(idx, idx) = blend(scaled_cov_(idx, idx), st->cov_samples(idx, idx) / st->group_cov_weight[g]);
      scaled_cov_(idx, other).setZero();
      scaled_cov_(other, idx).setZero();
    }
  } else if (st->cov_weight > 0) {
    scaled_cov_ = blend(scaled_cov_, st->cov_samples / st->cov_weight);
  }
}

void Pi2Optimizer::CountRollouts(const Eigen::VectorXd& costs, Pi2UpdateSummary* sum) const {
  // Summary bookkeeping: reused, evaluated and failed slots, and the best finite cost.
  for (int k = 0; k < static_cast<int>(costs.size()); ++k) {
    if (samples_[k].reused) ++sum->reused_rollouts;
    if (samples_[k].needs_evaluation) ++sum->evaluated_rollouts;
    if (!std::isfinite(costs[k])) {
      ++sum->failed_rollouts;
    } else if (sum->best_rollout < 0 || costs[k] < sum->best_cost) {
      sum->best_rollout = k;
      sum->best_cost = costs[k];
    }
  }
}

void Pi2Optimizer::KeepElites(const Eigen::VectorXd& costs, const std::vector<const Pi2RolloutCost*>& res) {
  // The best `reused` samples with finite costs, in order of cost (ties: lower slot first).
  std::vector<int> order;
  for (int k = 0; k < static_cast<int>(costs.size()); ++k)
    if (std::isfinite(costs[k])) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&costs](int a, int b) { return costs[a] < costs[b]; });
  order.resize(std::min<size_t>(order.size(), static_cast<size_t>(options_.reused)));
  std::vector<Elite> next;
  for (int k : order) {
    Elite e;
    e.theta = samples_[k].theta;
    e.origin_update = samples_[k].origin_update;
    e.origin_rollout = samples_[k].origin_rollout;
    if (!options_.reevaluate_reused) {
      e.has_result = true;
      e.result = *res[k];
    }
    next.push_back(std::move(e));
  }
  elites_ = std::move(next);
}

Pi2UpdateSummary Pi2Optimizer::Update(const std::vector<Pi2RolloutCost>& results) {
  // One update: the step from the results, the new mean and covariance, the elites, the next samples.
  const std::vector<const Pi2RolloutCost*> res = SlotResults(results);
  const bool episodic = options_.mode == "episodic";
  const int n_steps = episodic ? 0 : StepCount(res);

  Pi2UpdateSummary sum;
  sum.update = update_;
  sum.mean_before = mean_;
  sum.covariance_before = Covariance();
  std::vector<Eigen::VectorXd> eps(res.size());
  for (size_t k = 0; k < res.size(); ++k) eps[k] = samples_[k].theta - mean_;

  Step st = episodic ? EpisodicStep(res, eps) : TimeDependentStep(res, eps, n_steps);
  ApplyStep(&st);

  const int k_total = options_.rollouts;
  sum.step_weights = std::move(st.step_weights);
  sum.costs.assign(st.costs.data(), st.costs.data() + k_total);
  sum.weights.assign(st.weights.data(), st.weights.data() + k_total);
  sum.effective_sample_size = EffectiveSampleSize(st.weights);
  CountRollouts(st.costs, &sum);
  KeepElites(st.costs, res);

  ++update_;
  PrepareSamples();
  sum.mean = mean_;
  sum.covariance = Covariance();
  sum.stddev = std::sqrt(scaled_cov_.trace() / dimension());
  return sum;
}

std::vector<Pi2UpdateSummary> Pi2Optimizer::Optimize(const Pi2CostFunction& cost, int threads,
                                                     const Pi2UpdateCallback& on_update) {
  Require(static_cast<bool>(cost), "Pi2Optimizer::Optimize: no cost function");
  Require(threads >= 0, "Pi2Optimizer::Optimize: threads must be >= 0 (got " +
                            std::to_string(threads) + ")");
  std::vector<Pi2UpdateSummary> out;
  while (!done()) {
    const std::vector<Pi2Sample>& samples = samples_;
    std::vector<int> todo;
    for (const Pi2Sample& s : samples)
      if (s.needs_evaluation) todo.push_back(s.rollout);
    std::vector<Pi2RolloutCost> results(samples.size());
    // ParallelFor rethrows the lowest index's error, i.e. the lowest slot's, whatever the thread count.
    ParallelFor(static_cast<int>(todo.size()), threads, [&](int t, int thread) {
      const int k = todo[t];
      results[k] = cost(samples[k].theta, Pi2RolloutInfo{update_, k, thread});
    });
    out.push_back(Update(results));
    if (on_update) on_update(*this, out.back());
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Checkpoint state

void RequireStateHeader(const Json& state, const std::string& where, const std::string& format) {
  Require(state.is_object(), where + " must be a JSON object");
  Require(JsonField(state, "format", where) == format, where + ": format must be \"" + format + "\"");
  Require(JsonInt(state, "version", where) == 1, where + ": unsupported version");
}

Json ProblemToJson(const Pi2Problem& p) {
  return Json{{"initial_mean", VectorToJson(p.initial_mean)},
              {"scale", VectorToJson(p.scale)},
              {"lower", VectorToJson(p.lower)},
              {"upper", VectorToJson(p.upper)},
              {"block_sizes", p.block_sizes},
              {"names", p.names},
              {"group_of", p.group_of},
              {"group_active_updates", p.group_active_updates},
              {"group_held", p.group_held},
              {"group_first_update", p.group_first_update}};
}

Pi2Problem ProblemFromJson(const Json& jp, const std::string& wp) {
  Pi2Problem p;
  p.initial_mean = JsonToVector(JsonField(jp, "initial_mean", wp), wp + ".initial_mean");
  p.scale = JsonToVector(JsonField(jp, "scale", wp), wp + ".scale");
  p.lower = VectorWithInfFromJson(JsonField(jp, "lower", wp), wp + ".lower");
  p.upper = VectorWithInfFromJson(JsonField(jp, "upper", wp), wp + ".upper");
  try {
    p.block_sizes = JsonField(jp, "block_sizes", wp).get<std::vector<int>>();
    p.names = JsonField(jp, "names", wp).get<std::vector<std::string>>();
    if (jp.contains("group_of")) p.group_of = jp["group_of"].get<std::vector<int>>();
    if (jp.contains("group_active_updates")) p.group_active_updates = jp["group_active_updates"].get<std::vector<int>>();
    if (jp.contains("group_held")) p.group_held = jp["group_held"].get<std::vector<bool>>();
    if (jp.contains("group_first_update")) p.group_first_update = jp["group_first_update"].get<std::vector<int>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(wp + ".block_sizes/names/groups: " + e.what());
  }
  return p;
}

Json Pi2Optimizer::ToJson() const {
  const Json problem = ProblemToJson(problem_);
  Json elites = Json::array();
  for (const Elite& e : elites_) {
    Json je{{"theta", VectorToJson(e.theta)},
            {"origin_update", e.origin_update},
            {"origin_rollout", e.origin_rollout}};
    if (e.has_result) je["result"] = ResultToJson(e.result);
    elites.push_back(je);
  }
  return Json{{"format", "gaitlab.pi2_state"},
              {"version", 1},
              {"options", gaitlab::ToJson(options_)},
              {"problem", problem},
              {"update", update_},
              {"mean", VectorToJson(mean_)},
              {"scaled_covariance", gaitlab::ToJson(scaled_cov_)},
              {"elites", elites}};
}

Pi2Optimizer Pi2Optimizer::FromJson(const Json& state) {
  const std::string where = "PI2 state";
  RequireStateHeader(state, where, "gaitlab.pi2_state");
  Pi2Optimizer opt;
  try {
    gaitlab::FromJson(JsonField(state, "options", where), "pi2", &opt.options_);
  } catch (const Error&) {
    // Name the bad field ourselves: the generic message may not carry IsValid's reason.
    std::string why;
    if (!opt.options_.IsValid(&why)) throw Error(where + ": invalid options: " + why);
    throw;
  }
  opt.problem_ = ProblemFromJson(JsonField(state, "problem", where), where + ".problem");
  opt.Init();
  const int n = static_cast<int>(opt.problem_.initial_mean.size());
  opt.update_ = JsonInt(state, "update", where, 0);
  opt.mean_ = JsonToVector(JsonField(state, "mean", where), where + ".mean");
  Require(opt.mean_.size() == n, where + ".mean must hold " + std::to_string(n) + " finite numbers");
  opt.scaled_cov_ = JsonToMatrix(JsonField(state, "scaled_covariance", where), where + ".scaled_covariance");
  Require(opt.scaled_cov_.rows() == n && opt.scaled_cov_.cols() == n,
          where + ".scaled_covariance must be a finite " + std::to_string(n) + "x" + std::to_string(n) + " matrix");
  const Json& elites = JsonField(state, "elites", where);
  Require(elites.is_array() && static_cast<int>(elites.size()) <= opt.options_.reused,
          where + ".elites must be a list of at most options.reused entries");
  for (size_t i = 0; i < elites.size(); ++i) {
    const std::string we = where + ".elites[" + std::to_string(i) + "]";
    Elite e;
    e.theta = JsonToVector(JsonField(elites[i], "theta", we), we + ".theta");
    Require(e.theta.size() == n, we + ".theta must hold " + std::to_string(n) + " numbers");
    e.origin_update = JsonInt(elites[i], "origin_update", we);
    e.origin_rollout = JsonInt(elites[i], "origin_rollout", we);
    if (elites[i].contains("result")) {
      e.has_result = true;
      e.result = ResultFromJson(elites[i]["result"], we + ".result");
    }
    opt.elites_.push_back(std::move(e));
  }
  opt.PrepareSamples();
  return opt;
}

}  // namespace gaitlab
