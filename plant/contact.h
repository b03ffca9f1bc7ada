// Compliant foot-ground contact: sphere on the ground's surface (plant/terrain.h: a plane or
// a height field, against the local tangent plane under the sphere).
//
// Normal force (Hertz with Hunt-Crossley dissipation), per sphere of radius R at penetration
// d > 0 and penetration rate d_dot:
//     F_n = k d^(3/2) (1 + 1.5 c d_dot),   k = (4/3) E* sqrt(R),   F_n >= 0,
// with potential energy (2/5) k d^(5/2).  This is the force law of Simbody's HuntCrossleyForce.
//
// Friction: an elastic anchor per contact (the idea of Simbody 3.8's ExponentialSpringForce).
// While in contact each sphere owns an anchor point A on the ground. The tangential force is a
// spring-damper from the contact point C to A,
//     F_t = -k_t (C - A)_t - c_t v_t,   k_t = F_n / stick_length,   c_t = k_t * tangential_time,
// capped at mu F_n (mu = mu_s while sticking, mu_d while sliding).  Between integration
// intervals (every control tick) the anchors are updated: a sticking contact whose spring
// exceeds mu_s F_n starts sliding, and a sliding contact has its anchor dragged to
// mu_d * stick_length behind the contact point, against the slip direction; a sliding contact
// whose slip speed falls below transition_velocity sticks again. With contact.stick_on_reversal
// that is also looked for between updates: taking the slip linear in time from the last update's
// velocity to this one's, a slip that passed through a least speed below transition_velocity
// inside the interval (it slowed, reversed and sped up again) sticks too. At one update per 1 ms
// the light shank of ANYmal B or Solo12 otherwise reverses its slip every tick, its anchor
// jumping from one side to the other, and never sticks (±0.2 m/s and ±90 N at 1 ms, plant.h).
// Unlike a regularised Coulomb law (mu F_n / v_t stiffness), a sticking foot does not creep, and
// the tangential stiffness is bounded. The damping terms (normal 1.5 c k d^1.5, tangential c_t) are what limits
// an explicit step: on a light shank an explicit 1 ms step goes unstable at touch-down, so the
// plant integrates them linearly implicitly (plant.h, ContactSample::normal_damping).
#pragma once

#include <vector>

#include "Simbody.h"
#include "plant/params.h"
#include "plant/terrain.h"

namespace gaitlab {

/// The anchor state of one contact sphere (kept in a discrete state variable).
struct ContactAnchor {
  bool active = false;   ///< the sphere touched the ground at the last update
  bool sliding = false;  ///< sliding (mu_d) rather than sticking (mu_s)
  SimTK::Vec3 p_GA{0};   ///< anchor point on the ground surface, in G (m)
  SimTK::Vec3 slip_G{0};  ///< m/s, the slip velocity at the last update that left it sliding, in G
};

/// What the contact model says about one sphere in a given state.
struct ContactSample {
  double penetration = 0;     ///< m (> 0 in contact)
  double normal_force = 0;    ///< N, along the ground normal
  SimTK::Vec3 force_G{0};     ///< N, total force on the foot, in G
  SimTK::Vec3 p_GC{0};        ///< contact point, in G
  SimTK::UnitVec3 normal_G{0, 0, 1};  ///< the ground's normal at the contact (up), in G
  SimTK::Vec3 slip_velocity_G{0};  ///< m/s, tangential velocity of the contact point
  bool in_contact = false;
  bool sliding = false;
  bool capped = false;        ///< the tangential force sits on the friction cone
  /// The damping coefficients (N s/m): normal_damping = -dF_n/dv_n = 1.5 c k d^1.5 and
  /// tangential_damping = c_t, zero on the friction cone. The tangential force scales with F_n,
  /// so dF/dv = -(normal_damping / F_n) force_G n' - tangential_damping (I - n n'); read by the
  /// implicit step (plant.h).
  double normal_damping = 0;
  double tangential_damping = 0;
  double tangential_stiffness = 0;  ///< N/m, the anchor spring k_t (0 before the anchor exists or on the cone)
  SimTK::Vec3 p_BC{0};        ///< contact point in the foot body's frame (m)
  SimTK::Vec3 velocity_G{0};  ///< m/s, velocity of the contact point, in G
};

struct ContactSphere {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 p_BS;  ///< centre in the body frame (m)
  double radius;     ///< m
};

class FootContactForce : public SimTK::Force::Custom::Implementation {
 public:
  FootContactForce(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::GeneralForceSubsystem& forces,
                   std::vector<ContactSphere> spheres, const ContactParams& contact,
                   std::shared_ptr<const Terrain> terrain);

  /// Force on sphere i in this state (needs Stage::Velocity).
  ContactSample Sample(const SimTK::State& state, int i) const;
  /// Moves/creates/drops the anchors for the current state (call between integration intervals).
  /// `samples`, where given, must be Sample(state, i) of every sphere at this state and anchors
  /// (a caller that has them already); otherwise they are computed here.
  void UpdateAnchors(SimTK::State& state, const std::vector<ContactSample>* samples = nullptr) const;
  /// Sets the anchor of sphere i (e.g. to start a contact pre-loaded at static equilibrium).
  void SetAnchor(SimTK::State& state, int i, const ContactAnchor& anchor) const { UpdAnchors(state)[i] = anchor; }
  /// Whether some sphere's anchor is sliding (as the last update left it).
  bool AnySliding(const SimTK::State& state) const;
  /// Resets every anchor (no contact history).
  void ResetAnchors(SimTK::State& state) const;

  /// The samples of every sphere that calcForce computed on its last call since
  /// ClearLastSamples, or null where it has not run since (or applies no force): a step that
  /// realizes Dynamics and then needs the same samples reads them here instead of again.
  const std::vector<ContactSample>* LastSamples() const { return last_valid_ ? &last_ : nullptr; }
  void ClearLastSamples() const { last_valid_ = false; }

  /// false: compute samples for queries only, apply no force (another contact model is active).
  void SetApplyForces(bool apply) { apply_ = apply; }
  int NumSpheres() const { return static_cast<int>(spheres_.size()); }
  const ContactSphere& Sphere(int i) const { return spheres_[i]; }
  const Terrain& Ground() const { return *terrain_; }
  /// The ground's normal under a point (the local tangent plane's).
  SimTK::UnitVec3 NormalBelow(const SimTK::Vec3& p_G) const {
    double d;
    SimTK::UnitVec3 n;
    terrain_->Below(p_G, &d, &n);
    return n;
  }
  /// Signed height of a point above the ground surface (m), along the local normal.
  double HeightAbove(const SimTK::Vec3& p_G) const {
    double d;
    SimTK::UnitVec3 n;
    terrain_->Below(p_G, &d, &n);
    return d;
  }

  // Force::Custom::Implementation
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>& particleForces, SimTK::Vector& mobilityForces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override;
  void realizeTopology(SimTK::State& state) const override;

 private:
  const std::vector<ContactAnchor>& Anchors(const SimTK::State& state) const;
  std::vector<ContactAnchor>& UpdAnchors(SimTK::State& state) const;

  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::GeneralForceSubsystem& forces_;
  std::vector<ContactSphere> spheres_;
  ContactParams p_;
  std::shared_ptr<const Terrain> terrain_;
  bool apply_ = true;
  mutable SimTK::DiscreteVariableIndex anchors_index_;  // set once, at realizeTopology
  mutable std::vector<ContactSample> last_;  // calcForce's samples (LastSamples)
  mutable bool last_valid_ = false;
};

}  // namespace gaitlab
