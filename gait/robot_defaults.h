// Defaults derived from the robot: every setting the trot needs, for any quadruped, from what its
// URDF says (masses, inertias, leg geometry), by dynamic similarity with a reference robot.
//
// Reference.  The RCF's gains, foot paths and controller constants were tuned on HyQ
// (data/robots/hyq/hyq.urdf, 84.756 kg).  Another robot gets them carried over by the rules below,
// so that it moves like a geometrically scaled HyQ at the same Froude number.  Every rule is a
// ratio to HyQ's own measure, so HyQ gets its tuned values back.
//
// Measures (RobotMeasures), taken at the controller's start posture (StartFootPositions):
//   m      total mass (kg);  g gravity (m/s²)
//   l      leg height: mean vertical distance from the HAA joint to the foot-sphere centre (m)
//   h      hip height: l + the mean foot radius, the HAA joints' height above flat ground (m);
//          the Froude number of a speed v is Fr = v² / (g h)
//   w      half the lateral foot spread (mean |y| of the feet in the trunk frame, m)
//   I      the trunk's (root body's) principal moments of inertia about its COM (kg m²)
//   m_seg  the apparent mass at the foot of the lightest shank (kg): what the contact acts on at
//          touch-down
//   F      the standing load of one foot in a trot's two-foot stance, m g / 2 (N)
//
// Rules (λ = the HAA-to-foot height at the URDF's home pose over HyQ's, μ = m / m_HyQ: the
// policy's RobotScale, gait/trot_policy.h; λ equals l / l_HyQ where the home pose is the standing
// pose, as for HyQ, and is the stretched leg's height where the home pose is the all-zero one, as
// for ANYmal B and Solo12 — measured better there, see ScaleFromHyq; "×" multiplies HyQ's value;
// HyQ's reference figures are kRefLegHeight, kHyqMass, kRefHalfWidth, kRefTrunkInertiaZ,
// kRefHipHeight, kRefFootRadius):
//   speed        v = √(Fr g h); the default speed grid (RobotDefaults::TableSpeeds) runs up to Fr = 0.7
//                (HyQ's 2 m/s) in a round step (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 × 10^k m/s,
//                rounded down) of 8 speeds.
//   foot path    H × λ; f × 1/√λ (equal Fr: time scales as √(l/g)); d from the RCF schedule
//                looked up at HyQ's speed of the same Froude number; L = V d / f; the oscillator
//                rates (alpha, gamma, k_c, k_coup) × 1/√λ and the output's rate limit × √λ.
//   joint gains  KP × μλ (the same static joint sag under the weight: torque m g l over the sag
//                angle); KD × μλ√λ (the same damping ratio: KD ∝ KP × time scale).
//   trunk        roll/pitch KP × μ (w / w_HyQ)² / λ (I ω²: the roll inertia of the mass about the
//                foot line, m w², with ω ∝ √(g/l); λ rounded to 3 figures), KD × that × √λ (I ω);
//                heading (yaw) KP and KD × I_z / I_z,HyQ × 1/λ and × 1/√λ
//                (I ω² and I ω with ω ∝ √(g/l)); trunk height KP × 1/λ, height KD and speed KD
//                × 1/√λ here (m ω², m ω), and × μ inside the controller (TrotParams docs).
//   wrench       the stance force distribution's least squares (plant/statics.h) weighs moment
//                rows (N m, ∝ m g l) against force rows (N, ∝ m g) through trot.wrench_length:
//                1 m × l / l_HyQ, l the leg height at the start posture (the feet's lever arms
//                as the robot stands, not λ's home-pose leg).  With a fixed 1 m, a scaled copy
//                of HyQ weighs its moments as if they were too small and does not trot like HyQ
//                even with its time steps scaled too: HyQ × 0.3 at Fr 0.3 rolled 0.11–0.15 rad
//                (seeds 0–2) and saturated its joints 35× as often, against HyQ's 0.04 rad;
//                with the scaled length 0.04 rad (test_robot_defaults.cpp checks it).
//   ground       the same Hertz depth relative to h: E* × μ √(R_HyQ / R) (h_HyQ / h)^1.5 (R the
//                foot radius; depth δ ∝ (F / (E* √R))^(2/3) with F ∝ m); the same restitution at
//                impact speeds ∝ √(g h): Hunt–Crossley c × √(h_HyQ / h); the friction anchor's
//                deflection × λ and its time constant × √λ.  (Ground and robot are one
//                similarity pair: a 2.5 kg robot on HyQ's ground bounces at 30 Hz with 2% damping.)
//   contact      a foot counts as in stance above 20 N × μ (10% of HyQ's standing foot load);
//                the compliant joint stops are stiffened like KP (× μλ).
//   time         speed ramp × √λ; the speed loop's integral time × √λ (its force cap is a fraction
//                of the weight, not scaled); the phase estimator's frequency range and rates × 1/√λ,
//                its time constants × √λ.
//   integration  the fixed step h is the largest sim.step / 2^k (0.5 ms / 2^k: never above the
//                step the contact models were validated at) at which a semi-explicit
//                Euler step of the contact oscillator m_seg x'' = −c x' − k x is stable with a
//                margin: with a = h c / m_seg and b = h² k / m_seg, the step's matrix
//                [[1 − b, h(1 − a)], [−b/h, 1 − a]] has both eigenvalues inside the unit circle
//                iff a < 2 and a + b/2 < 2 (Jury), so (a + b/2) / 2 ≤ 0.8 is required of the
//                normal (c = 1.5 c_HC F, k = 1.5 F / δ, δ the Hertz depth under F) and the
//                tangential (k = F / stick_length, c = k tangential_time) oscillator at the
//                standing load F, and of the knee in its compliant limit stop (moment of the
//                shank about the knee, m_seg s², against limits.stop_stiffness and
//                stop_damping + the URDF damping).  m_seg is the apparent mass of the lightest shank at its foot
//                (moment of inertia about the knee over the knee-to-foot distance squared).
//                HyQ (0.225 kg): 0.74 at 0.5 ms, 1.38 at 1 ms, so 0.5 ms; ANYmal B (0.124 kg):
//                1.19 at 1 ms, so 0.5 ms. With sim.implicit_contact (the default) the damping is
//                implicit and the spring explicit: v+ (1 + a) = v − (b/h) x, x+ = x + h v+ has
//                trace (2 + a − b)/(1 + a) and determinant 1/(1 + a), stable iff b < 4 + 2a, so
//                b / (4 + 2a) ≤ 0.8 is required (`info` prints the larger of it and the knee
//                stop's: HyQ 0.29, ANYmal B 0.21, Solo12 0.19 at 1 ms); with sim.implicit_stiffness
//                too the contact oscillators are stable at any step (plant.h) and only the knee
//                stop counts.
// Settings that are not gains (counts, shapes, dimensionless fractions) are not scaled.  Derived
// controller constants are rounded to 3 significant figures (what `gaitlab info` prints is what
// runs; HyQ's come out exactly as tuned).  The policy (foot path, Von Mises gain weights) is PI2's
// starting point and is not rounded.
//
// Overrides: a robot's profile (`overrides`), --config and --set replace any derived value.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "gait/leg_kinematics.h"
#include "gait/trot_controller.h"
#include "lib/config.h"
#include "plant/params.h"
#include "plant/robot_model.h"

namespace gaitlab {

/// HyQ's trunk yaw moment, the reference of the heading gains (kHyqMass, kRefLegHeight and
/// kRefHalfWidth, the others, are in gait/trot_policy.h).
constexpr double kRefTrunkInertiaZ = 9.1954910999999999;  ///< kg m², HyQ trunk's yaw moment (URDF, exact)
constexpr double kRefHipHeight = 0.5956740560086303;     ///< m, HyQ's h (RobotMeasures, exact)
constexpr double kRefFootRadius = 0.02175;               ///< m, HyQ's foot spheres
/// The Froude number of the top of the default speed range (HyQ at 2 m/s).
constexpr double kMaxDefaultFroude = 0.7;


/// What the defaults are derived from (header notes), at the start posture.
struct RobotMeasures {
  double mass = 0;          ///< kg
  double gravity = 9.81;    ///< m/s²
  double leg_height = 0;    ///< m, l
  double hip_height = 0;    ///< m, h = l + foot radius
  double half_width = 0;    ///< m, w
  double half_length = 0;   ///< m, mean |x| of the feet from their centroid
  double leg_length = 0;    ///< m, mean thigh + shank (the full reach)
  Eigen::Vector3d trunk_inertia = Eigen::Vector3d::Zero();  ///< kg m², principal moments, ascending
  double trunk_inertia_z = 0;  ///< kg m², moment about the trunk's vertical (yaw) axis
  double lightest_segment = 0; ///< kg, m_seg
  std::string lightest_link;   ///< its link
  double shank_length = 0;     ///< m, knee-to-foot distance of that shank
  double knee_damping = 0;     ///< Nm s/rad, its knee's URDF <dynamics damping>
  double foot_load = 0;        ///< N, F = m g / 2
  std::array<int, kNumLegs> knee{};  ///< LegGeometry::knee per leg
};

/// Every default derived for one robot.
struct RobotDefaults {
  RobotMeasures measures;
  RobotScale scale;         ///< the policy's factors (gait/trot_policy.h)
  TrotParams trot;          ///< controller settings, estimator included
  PlantParams plant;        ///< contact, limits, sim with the stable step
  double stability = 0;     ///< the integration stability measure at plant.sim.step (≤ 0.8; 1 = bound)
  /// m/s at Froude number `froude` (v = √(Fr g h)).
  double SpeedAtFroude(double froude) const;
  /// The Froude number of `speed`.
  double Froude(double speed) const;
  /// The default table speeds (header notes: 8 round steps up to Fr = 0.7).
  std::vector<double> TableSpeeds() const;
  /// The default evaluation speeds: between the table's grid points (1.6, 3.6, 5.2, 7.2 steps).
  std::vector<double> EvaluationSpeeds() const;
  /// Everything above as JSON (what `gaitlab info` prints).
  Json ToJsonValue() const;
};

/// Measures and derives.  `gravity` and the plant's contact/limit/sim settings start from
/// `base` (its defaults normally; a profile's or the user's contact model where given before).
RobotDefaults DeriveDefaults(const RobotModel& model, const Legs& legs, const PlantParams& base = {});

}  // namespace gaitlab
