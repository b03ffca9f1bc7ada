#include "plant/bench.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "lib/error.h"
#include "plant/scenarios.h"

namespace gaitlab {

using SimTK::Vec3;
using SimTK::Vector;

namespace {

// Tracks per-foot slip: the integral of the contact point's tangential speed over a stance.
struct SlipMeter {
  std::vector<double> current;
  std::vector<bool> was_in_contact;
  double max = 0, sum = 0;
  int phases = 0;
  explicit SlipMeter(int feet) : current(feet, 0.0), was_in_contact(feet, false) {}
  void Sample(const Plant& plant, double dt, bool record) {
    for (int f = 0; f < plant.NumFeet(); ++f) {
      const ContactSample c = plant.FootContact(f);
      if (c.in_contact) {
        current[f] += c.slip_velocity_G.norm() * dt;
      } else if (was_in_contact[f]) {
        if (record) {
          max = std::max(max, current[f]);
          sum += current[f];
          ++phases;
        }
        current[f] = 0;
      }
      was_in_contact[f] = c.in_contact;
    }
  }
};

template <class TorqueFn>
BenchFigures Loop(const std::string& name, Plant& plant, double duration, TorqueFn torques) {
  BenchFigures out;
  out.name = name;
  double dhdx, dhdy;  // the base's standing height above the ground under it
  const double z0 = plant.BasePose().p()[2] - plant.Ground().Height(plant.BasePose().p()[0], plant.BasePose().p()[1], &dhdx, &dhdy);
  const int ticks = TickCount(duration, plant.Params().sim.control_period, "bench duration");
  const long steps0 = plant.NumSteps(), evals0 = plant.NumEvaluations();
  SlipMeter slip(plant.NumFeet());
  const double dt = plant.Params().sim.control_period;
  double wall = 0;
  int done = 0;
  for (int k = 0; k < ticks; ++k) {
    const Vector tau = torques(plant);
    const auto t0 = std::chrono::steady_clock::now();
    out.status = plant.Step(tau);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++done;
    if (!out.status.ok()) break;
    slip.Sample(plant, dt, plant.Time() > 0.5);
    if (HasFallen(plant, z0)) out.fell = true;
  }
  out.sim_time = done * dt;
  out.wall_time = wall;
  out.rtf = wall > 0 ? out.sim_time / wall : 0;
  out.steps_per_second = wall > 0 ? (plant.NumSteps() - steps0) / wall : 0;
  out.evals_per_tick = done > 0 ? double(plant.NumEvaluations() - evals0) / done : 0;
  out.max_stance_slip = slip.max;
  out.stance_phases = slip.phases;
  out.mean_stance_slip = slip.phases ? slip.sum / slip.phases : 0;
  return out;
}

// Joints on the chain from foot f up to the root, as joint indices.
std::vector<int> LegJoints(const Plant& plant, int foot) {
  std::vector<int> out;
  for (int b = plant.Model().feet[foot].body; b > 0; b = plant.Model().bodies[b].parent)
    for (int j = 0; j < plant.NumJoints(); ++j)
      if (plant.JointSpec(j).link == plant.Model().bodies[b].link) out.push_back(j);
  return out;
}

// Joint offsets (plant joint order, zero off the leg) that raise foot f by `lift` m straight up
// from where it stands in `home`, the base held: the leg's inverse kinematics solved exactly, by
// damped least squares within the joint limits. A first-order step (J+ lift) is wrong where a
// leg is straight or nearly so: there the vertical is (nearly) singular, and J+ asks for a huge
// bend (ANYmal B's zero pose: 2.0 rad of joint motion for 8 cm, the foot rising 27 cm) or moves
// only the abduction (Solo12's: 3 mm). From a straight leg no first-order step shortens it, so the
// solve starts from home and from home with each leg joint bent 0.1 rad either way, and keeps the
// converged solution nearest home.
Vector LiftOffsets(Plant& plant, int f, double lift, const Vector& home) {
  const std::vector<int> leg = LegJoints(plant, f);
  const int n = int(leg.size());
  if (n == 0) return Vector(plant.NumJoints(), 0.0);
  plant.SetJointPositions(home);
  const Vec3 target = plant.FootPosition(f) + Vec3(0, 0, lift);
  // Damped least squares from q (its leg entries only change), within the joint limits; returns
  // the remaining foot position error (m).
  auto solve = [&](Vector& q) {
    double err = SimTK::Infinity;
    for (int it = 0; it < 100; ++it) {
      for (int j : leg) q[j] = std::clamp(q[j], plant.JointSpec(j).lower, plant.JointSpec(j).upper);
      plant.SetJointPositions(q);
      const Vec3 e = target - plant.FootPosition(f);
      err = e.norm();
      if (err < 1e-6) break;
      const SimTK::Matrix J = plant.FootJacobian(f);
      Eigen::MatrixXd Jl(3, n);
      for (int k = 0; k < n; ++k)
        for (int r = 0; r < 3; ++r) Jl(r, k) = J(r, plant.JointU(leg[k]));
      // (J' J + mu I) dq = J' e, mu = (1e-3 * |J|)^2: damped where the leg is (nearly) straight
      const double mu = 1e-6 * Jl.squaredNorm();
      Eigen::VectorXd dq = (Jl.transpose() * Jl + mu * Eigen::MatrixXd::Identity(n, n))
                               .ldlt()
                               .solve(Jl.transpose() * Eigen::Vector3d(e[0], e[1], e[2]));
      const double step = dq.norm();
      if (step > 0.2) dq *= 0.2 / step;  // rad per iteration at most
      for (int k = 0; k < n; ++k) q[leg[k]] += dq(k);
    }
    return err;
  };
  Vector best;
  double best_norm = SimTK::Infinity;
  for (int start = 0; start <= 2 * n; ++start) {
    Vector q = home;
    if (start > 0) q[leg[(start - 1) / 2]] += (start % 2 ? 0.1 : -0.1);
    if (solve(q) > 1e-4 * std::max(lift, 1e-3)) continue;  // not converged from this start
    const Vector dq = q - home;  // zero off the leg
    if (dq.normSqr() < best_norm) {
      best_norm = dq.normSqr();
      best = dq;
    }
  }
  Require(best_norm < SimTK::Infinity, [&] {
    return "trot pattern: foot " + std::to_string(f) + " cannot be lifted by " + std::to_string(lift) +
           " m within its joint limits";
  });
  return best;
}

}  // namespace

BenchFigures BenchStand(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration) {
  Plant plant(std::move(model), params);
  const JointHold hold = StandOnGround(plant, 0.0);
  return Loop("stand", plant, duration, [&](const Plant& p) { return hold.Torques(p); });
}

TrotPattern MakeTrotPattern(Plant& plant, double frequency, double lift) {
  const JointHold hold = StandOnGround(plant, 0.0);
  TrotPattern out;
  const int nf = plant.NumFeet();
  // Diagonal pairs from the feet's positions in the base frame: (front-left, hind-right) vs the rest.
  const SimTK::Transform X_GB = plant.BasePose();
  out.pair.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec3 p_B = ~X_GB * plant.FootPosition(f);
    out.pair[f] = (p_B[0] > 0) == (p_B[1] > 0) ? 0 : 1;
  }
  // Feed-forward with each pair in stance, and the joint offsets lifting each foot by `lift`.
  out.ff.resize(2);
  for (int s = 0; s < 2; ++s) {
    std::vector<bool> stance(nf);
    for (int f = 0; f < nf; ++f) stance[f] = out.pair[f] == s;
    out.ff[s] = SolveStaticStance(plant, stance).joint_torques;
  }
  out.lift_dq.assign(nf, Vector(plant.NumJoints(), 0.0));
  for (int f = 0; f < nf; ++f) out.lift_dq[f] = LiftOffsets(plant, f, lift, hold.q_ref);
  plant.SetJointPositions(hold.q_ref);
  out.q_home = hold.q_ref;
  out.kp = hold.kp;
  out.kd = hold.kd;
  out.omega = 2 * M_PI * frequency;
  return out;
}

Vector TrotPattern::Torques(double t, const Vector& q, const Vector& qd) const {
  const double phase = std::sin(omega * t);
  const int swinging = phase >= 0 ? 0 : 1;  // pair 0 swings during the first half cycle
  const double a = std::abs(phase);
  Vector q_ref = q_home, qd_ref(q.size(), 0.0);
  for (size_t f = 0; f < pair.size(); ++f)
    if (pair[f] == swinging) {
      q_ref += a * lift_dq[f];
      qd_ref += (omega * std::cos(omega * t) * (phase >= 0 ? 1 : -1)) * lift_dq[f];
    }
  const Vector& tau_ff = ff[1 - swinging];
  Vector tau(q.size());
  for (int j = 0; j < q.size(); ++j) tau[j] = tau_ff[j] + kp[j] * (q_ref[j] - q[j]) + kd[j] * (qd_ref[j] - qd[j]);
  return tau;
}

BenchFigures BenchTrotPattern(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                              double frequency, double lift) {
  Plant plant(std::move(model), params);
  const TrotPattern pattern = MakeTrotPattern(plant, frequency, lift);
  return Loop("trot_pattern", plant, duration, [&](const Plant& p) {
    return pattern.Torques(p.Time(), p.JointPositions(), p.JointVelocities());
  });
}

SlipSpread BenchSlipSpread(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                           int runs, double spread, double frequency, double lift) {
  Require(runs >= 1, "BenchSlipSpread: runs must be >= 1");
  Require(std::isfinite(spread) && spread >= 0 && spread < 1, "BenchSlipSpread: spread must be in [0, 1)");
  SlipSpread out;
  std::vector<double> slips;
  for (int k = 0; k < runs; ++k) {
    const double factor = runs == 1 ? 1.0 : 1.0 + spread * (double(k) / (runs - 1) - 0.5);
    PlantParams p = params;
    p.contact.static_friction *= factor;
    p.contact.dynamic_friction *= factor;
    out.factors.push_back(factor);
    out.runs.push_back(BenchTrotPattern(model, p, duration, frequency, lift));
    slips.push_back(out.runs.back().mean_stance_slip);
  }
  double sum = 0, ss = 0;
  for (double m : slips) sum += m;
  out.mean = sum / runs;
  for (double m : slips) ss += (m - out.mean) * (m - out.mean);
  out.sd = runs > 1 ? std::sqrt(ss / (runs - 1)) : 0.0;
  const auto [lo, hi] = std::minmax_element(slips.begin(), slips.end());
  out.min = *lo;
  out.max = *hi;
  return out;
}

}  // namespace gaitlab
