#include "learn/cmaes.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "lib/error.h"
#include "lib/format.h"
#include "lib/random.h"

namespace gaitlab {

namespace {
constexpr std::uint32_t kSampleStream = 1;  // the same stream `a` as PI2's exploration noise

Eigen::VectorXd Select(const Eigen::VectorXd& v, const std::vector<int>& idx) {
  Eigen::VectorXd out(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) out[i] = v[idx[i]];
  return out;
}

Eigen::MatrixXd Select(const Eigen::MatrixXd& m, const std::vector<int>& idx) {
  Eigen::MatrixXd out(idx.size(), idx.size());
  for (size_t i = 0; i < idx.size(); ++i)
    for (size_t j = 0; j < idx.size(); ++j) out(i, j) = m(idx[i], idx[j]);
  return out;
}
}  // namespace

bool CmaEsOptions::IsValid(std::string* why) const {
  if (rollouts < 2) return Fail(why, "rollouts must be at least 2 (got " + FormatNumber(rollouts) + ")");
  if (updates < 0) return Fail(why, "updates must be >= 0 (got " + FormatNumber(updates) + ")");
  if (seed < 0) return Fail(why, "seed must be >= 0 (got " + FormatNumber(seed) + ")");
  if (!(initial_stddev > 0) || !std::isfinite(initial_stddev))
    return Fail(why, "initial_stddev must be > 0 (got " + FormatNumber(initial_stddev) + ")");
  if (bound_handling != "reflect" && bound_handling != "clip")
    return Fail(why, "bound_handling must be \"reflect\" or \"clip\" (got \"" + bound_handling + "\")");
  return true;
}

CmaEsOptimizer::Constants CmaEsOptimizer::DefaultConstants(int n, int lambda) {
  // Hansen (2016), Table 1, positive weights only.
  Constants c;
  c.mu = lambda / 2;
  c.weights.resize(c.mu);
  for (int i = 0; i < c.mu; ++i) c.weights[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  c.weights /= c.weights.sum();
  c.mu_eff = 1.0 / c.weights.squaredNorm();
  const double nn = n;
  c.c_sigma = (c.mu_eff + 2) / (nn + c.mu_eff + 5);
  c.d_sigma = 1 + 2 * std::max(0.0, std::sqrt((c.mu_eff - 1) / (nn + 1)) - 1) + c.c_sigma;
  c.c_c = (4 + c.mu_eff / nn) / (nn + 4 + 2 * c.mu_eff / nn);
  c.c_1 = 2 / ((nn + 1.3) * (nn + 1.3) + c.mu_eff);
  c.c_mu = std::min(1 - c.c_1, 2 * (c.mu_eff - 2 + 1 / c.mu_eff) / ((nn + 2) * (nn + 2) + c.mu_eff));
  c.chi_n = std::sqrt(nn) * (1 - 1 / (4 * nn) + 1 / (21 * nn * nn));
  return c;
}

CmaEsOptimizer::CmaEsOptimizer(Pi2Problem problem, CmaEsOptions options)
    : options_(std::move(options)), problem_(std::move(problem)) {
  std::string why;
  const bool valid = options_.IsValid(&why);  // before `why` is read below
  Require(valid, "invalid CMA-ES options: " + why);
  CompleteProblem(&problem_);
  const int n = static_cast<int>(problem_.initial_mean.size());
  mean_ = problem_.initial_mean;
  sigma_ = options_.initial_stddev;
  C_ = Eigen::MatrixXd::Identity(n, n);
  p_sigma_ = Eigen::VectorXd::Zero(n);
  p_c_ = Eigen::VectorXd::Zero(n);
  PrepareSamples();
}

std::vector<int> CmaEsOptimizer::ActiveCoordinates(int update) const {
  std::vector<int> out;
  for (int j = 0; j < mean_.size(); ++j)
    if (GroupActive(problem_, problem_.group_of.empty() ? 0 : problem_.group_of[j], update)) out.push_back(j);
  return out;
}

void CmaEsOptimizer::PrepareSamples() {
  samples_.clear();
  if (done()) return;
  const std::vector<int> active = ActiveCoordinates(update_);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Select(C_, active));
  const Eigen::MatrixXd BD = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0).cwiseSqrt().asDiagonal();
  for (int k = 0; k < options_.rollouts; ++k) {
    Pi2Sample s;
    s.update = update_;
    s.rollout = k;
    s.origin_update = update_;
    s.origin_rollout = k;
    RandomStream rng(static_cast<std::uint64_t>(options_.seed), kSampleStream, static_cast<std::uint32_t>(update_),
                     static_cast<std::uint32_t>(k));
    const Eigen::VectorXd y = BD * rng.NormalVector(static_cast<int>(active.size()));
    s.theta = mean_;
    for (size_t i = 0; i < active.size(); ++i)
      s.theta[active[i]] += sigma_ * problem_.scale[active[i]] * y[i];
    ApplyBounds(problem_, options_.bound_handling, &s.theta);
    samples_.push_back(std::move(s));
  }
}

Pi2UpdateSummary CmaEsOptimizer::Update(const std::vector<Pi2RolloutCost>& results) {
  Require(!done(), "CMA-ES: Update after the last update");
  const int lambda = options_.rollouts;
  Require(static_cast<int>(results.size()) == lambda,
          "CMA-ES: " + std::to_string(results.size()) + " results for " + std::to_string(lambda) + " samples");
  Pi2UpdateSummary sum;
  sum.update = update_;
  sum.mean_before = mean_;
  sum.covariance_before = problem_.scale.asDiagonal() * (sigma_ * sigma_ * C_) * problem_.scale.asDiagonal();
  sum.costs.resize(lambda);
  sum.weights.assign(lambda, 0.0);
  std::vector<int> order;
  for (int k = 0; k < lambda; ++k) {
    sum.costs[k] = results[k].cost;
    ++sum.evaluated_rollouts;
    if (!std::isfinite(results[k].cost)) {
      ++sum.failed_rollouts;
      continue;
    }
    order.push_back(k);
    if (sum.best_rollout < 0 || results[k].cost < sum.best_cost) {
      sum.best_rollout = k;
      sum.best_cost = results[k].cost;
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return results[a].cost < results[b].cost; });

  const std::vector<int> active = ActiveCoordinates(update_);
  const int n = static_cast<int>(active.size());
  const Constants c = DefaultConstants(std::max(n, 1), lambda);
  if (n > 0 && static_cast<int>(order.size()) >= c.mu) {  // else (nothing free, or too many failures) kept
    // Steps of the best mu samples in scaled coordinates, from the evaluated (folded) points.
    const Eigen::VectorXd m = Select(mean_, active), s = Select(problem_.scale, active);
    std::vector<Eigen::VectorXd> y(c.mu);
    Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < c.mu; ++i) {
      y[i] = (Select(samples_[order[i]].theta, active) - m).cwiseQuotient(s) / sigma_;
      y_w += c.weights[i] * y[i];
      sum.weights[order[i]] = c.weights[i];
    }
    const Eigen::MatrixXd Ca = Select(C_, active);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Ca);
    const Eigen::VectorXd d = eig.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
    const Eigen::MatrixXd C_inv_sqrt = eig.eigenvectors() * d.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
    Eigen::VectorXd ps = Select(p_sigma_, active), pc = Select(p_c_, active);
    ps = (1 - c.c_sigma) * ps + std::sqrt(c.c_sigma * (2 - c.c_sigma) * c.mu_eff) * (C_inv_sqrt * y_w);
    const double gen = update_ + 1;
    const bool h_sigma =
        ps.norm() / std::sqrt(1 - std::pow(1 - c.c_sigma, 2 * gen)) < (1.4 + 2.0 / (n + 1)) * c.chi_n;
    pc = (1 - c.c_c) * pc + (h_sigma ? std::sqrt(c.c_c * (2 - c.c_c) * c.mu_eff) : 0.0) * y_w;
    const double delta_h = (1 - (h_sigma ? 1.0 : 0.0)) * c.c_c * (2 - c.c_c);
    Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < c.mu; ++i) rank_mu += c.weights[i] * y[i] * y[i].transpose();
    Eigen::MatrixXd Cn = (1 + c.c_1 * delta_h - c.c_1 - c.c_mu) * Ca + c.c_1 * pc * pc.transpose() + c.c_mu * rank_mu;
    Cn = 0.5 * (Cn + Cn.transpose());
    const double sigma_new = sigma_ * std::exp((c.c_sigma / c.d_sigma) * (ps.norm() / c.chi_n - 1));
    for (int i = 0; i < n; ++i) {
      mean_[active[i]] += sigma_ * s[i] * y_w[i];
      p_sigma_[active[i]] = ps[i];
      p_c_[active[i]] = pc[i];
      for (int j = 0; j < n; ++j) C_(active[i], active[j]) = Cn(i, j);
    }
    ApplyBounds(problem_, "clip", &mean_);
    sigma_ = sigma_new;
    sum.effective_sample_size = c.mu_eff;
  }
  ++update_;
  sum.mean = mean_;
  sum.covariance = problem_.scale.asDiagonal() * (sigma_ * sigma_ * C_) * problem_.scale.asDiagonal();
  const std::vector<int> next = ActiveCoordinates(update_);
  double tr = 0;
  for (int j : next) tr += C_(j, j);
  sum.stddev = next.empty() ? 0.0 : sigma_ * std::sqrt(tr / next.size());
  PrepareSamples();
  return sum;
}

Json CmaEsOptimizer::ToJson() const {
  return Json{{"format", "gaitlab.cmaes_state"},
              {"version", 1},
              {"options",
               {{"rollouts", options_.rollouts},
                {"updates", options_.updates},
                {"seed", options_.seed},
                {"initial_stddev", options_.initial_stddev},
                {"bound_handling", options_.bound_handling}}},
              {"problem", ProblemToJson(problem_)},
              {"update", update_},
              {"mean", gaitlab::ToJson(mean_)},
              {"sigma", sigma_},
              {"C", gaitlab::ToJson(C_)},
              {"p_sigma", gaitlab::ToJson(p_sigma_)},
              {"p_c", gaitlab::ToJson(p_c_)}};
}

CmaEsOptimizer CmaEsOptimizer::FromJson(const Json& state) {
  const std::string where = "CMA-ES state";
  RequireStateHeader(state, where, "gaitlab.cmaes_state");
  CmaEsOptimizer opt;
  const Json& o = JsonField(state, "options", where);
  const std::string wo = where + ".options";
  opt.options_.rollouts = JsonInt(o, "rollouts", wo);
  opt.options_.updates = JsonInt(o, "updates", wo, 0);
  opt.options_.seed = JsonInt(o, "seed", wo, 0);
  opt.options_.initial_stddev = JsonNumber(o, "initial_stddev", wo);
  opt.options_.bound_handling = JsonString(o, "bound_handling", wo);
  std::string why;
  const bool valid = opt.options_.IsValid(&why);
  Require(valid, wo + ": " + why);
  opt.problem_ = ProblemFromJson(JsonField(state, "problem", where), where + ".problem");
  CompleteProblem(&opt.problem_);
  const int n = static_cast<int>(opt.problem_.initial_mean.size());
  opt.update_ = JsonInt(state, "update", where, 0);
  opt.mean_ = JsonToVector(JsonField(state, "mean", where), where + ".mean");
  opt.sigma_ = JsonNumber(state, "sigma", where);
  opt.C_ = JsonToMatrix(JsonField(state, "C", where), where + ".C");
  opt.p_sigma_ = JsonToVector(JsonField(state, "p_sigma", where), where + ".p_sigma");
  opt.p_c_ = JsonToVector(JsonField(state, "p_c", where), where + ".p_c");
  Require(opt.mean_.size() == n && opt.p_sigma_.size() == n && opt.p_c_.size() == n,
          where + ": mean, p_sigma and p_c must hold " + std::to_string(n) + " numbers");
  Require(opt.C_.rows() == n && opt.C_.cols() == n, where + ".C must be " + std::to_string(n) + "x" + std::to_string(n));
  Require(opt.sigma_ > 0 && std::isfinite(opt.sigma_), where + ".sigma must be > 0");
  opt.PrepareSamples();
  return opt;
}

std::unique_ptr<EpisodicOptimizer> OptimizerFromJson(const Json& state) {
  Require(state.is_object() && state.contains("format") && state["format"].is_string(),
          "optimizer state: no \"format\"");
  const std::string format = state["format"].get<std::string>();
  if (format == "gaitlab.cmaes_state") return std::make_unique<CmaEsOptimizer>(CmaEsOptimizer::FromJson(state));
  if (format == "gaitlab.pi2_state") return std::make_unique<Pi2Optimizer>(Pi2Optimizer::FromJson(state));
  throw Error("optimizer state: unknown format \"" + format + "\"");
}

}  // namespace gaitlab
