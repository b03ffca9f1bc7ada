// CMA-ES: the (mu/mu_W, lambda) covariance matrix adaptation evolution strategy with cumulative
// step-size adaptation, rank-one and rank-mu covariance updates (Hansen, "The CMA Evolution
// Strategy: A Tutorial", arXiv:1604.00772, Table 1 and eqs. 38-47 with their default constants).
// No C++ CMA-ES is packaged by Debian, so it is written here, behind the same problem and
// ask/tell interface as PI2 (learn/pi2.h), for the learner's optimiser comparison.
//
// Coordinates.  CMA-ES runs in the problem's scaled units, x = S^-1 theta (S = diag(scale)), with
// the initial step size sigma_0 = initial_stddev: the same first exploration as PI2 with the
// same options.  Samples: theta_k = S (m + sigma B D z_k), z_k from RandomStream(seed, 1, update,
// k), folded into the box like PI2's (reflection or clipping); the update uses the evaluated
// (folded) points, y_k = (x_k - m) / sigma.  Non-finite costs rank last.  There is no reuse of
// elites: every update evaluates `rollouts` fresh samples (lambda = rollouts, mu = lambda / 2).
//
// Parameter groups.  A held group, or one whose schedule has ended (Pi2Problem::group_held,
// group_active_updates), is fixed at its mean; the strategy then runs on the remaining
// coordinates with the marginal covariance and evolution paths there.  All groups are ranked by
// the total `cost` (CMA-ES has no per-group weighting; group_costs are ignored).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "learn/pi2.h"
#include "lib/json.h"

namespace gaitlab {

struct CmaEsOptions {
  int rollouts = 10;            ///< lambda
  int updates = 50;             ///< generations
  int seed = 0;                 ///< samples depend on (seed, update, rollout) only
  double initial_stddev = 1.0;  ///< sigma_0, scaled units
  std::string bound_handling = "reflect";
  bool IsValid(std::string* why) const;
};

class CmaEsOptimizer final : public EpisodicOptimizer {
 public:
  /// Throws Error naming the field if the options or the problem are invalid.
  CmaEsOptimizer(Pi2Problem problem, CmaEsOptions options);

  int update() const override { return update_; }
  bool done() const override { return update_ >= options_.updates; }
  const Eigen::VectorXd& mean() const override { return mean_; }
  const std::vector<Pi2Sample>& Samples() const override { return samples_; }
  Pi2UpdateSummary Update(const std::vector<Pi2RolloutCost>& results) override;
  Json ToJson() const override;
  static CmaEsOptimizer FromJson(const Json& state);
  std::unique_ptr<EpisodicOptimizer> Clone() const override { return std::make_unique<CmaEsOptimizer>(*this); }

  const CmaEsOptions& options() const { return options_; }
  const Pi2Problem& problem() const { return problem_; }
  double sigma() const { return sigma_; }
  const Eigen::MatrixXd& C() const { return C_; }  ///< scaled units
  /// The strategy's constants for n free coordinates (Hansen's defaults), exposed for tests.
  struct Constants {
    int mu = 0;
    Eigen::VectorXd weights;  ///< mu positive recombination weights, summing to 1
    double mu_eff = 0, c_sigma = 0, d_sigma = 0, c_c = 0, c_1 = 0, c_mu = 0, chi_n = 0;
  };
  static Constants DefaultConstants(int n, int lambda);

 private:
  CmaEsOptimizer() = default;
  void PrepareSamples();
  std::vector<int> ActiveCoordinates(int update) const;

  CmaEsOptions options_;
  Pi2Problem problem_;
  int update_ = 0;
  Eigen::VectorXd mean_;           // parameter units
  double sigma_ = 1;
  Eigen::MatrixXd C_;              // scaled units
  Eigen::VectorXd p_sigma_, p_c_;  // evolution paths, scaled units
  std::vector<Pi2Sample> samples_;
};

/// Restores a Pi2Optimizer or a CmaEsOptimizer from its ToJson() (told apart by "format").
std::unique_ptr<EpisodicOptimizer> OptimizerFromJson(const Json& state);

}  // namespace gaitlab
