#include "plant/contact.h"

#include <cmath>

#include "lib/error.h"

namespace gaitlab {

using SimTK::Vec3;

FootContactForce::FootContactForce(const SimTK::SimbodyMatterSubsystem& matter,
                                   const SimTK::GeneralForceSubsystem& forces,
                                   std::vector<ContactSphere> spheres, const ContactParams& contact,
                                   std::shared_ptr<const Terrain> terrain)
    : matter_(matter), forces_(forces), spheres_(std::move(spheres)), p_(contact), terrain_(std::move(terrain)) {}

void FootContactForce::realizeTopology(SimTK::State& state) const {
  anchors_index_ = forces_.allocateDiscreteVariable(
      state, SimTK::Stage::Dynamics, new SimTK::Value<std::vector<ContactAnchor>>(
                                         std::vector<ContactAnchor>(spheres_.size())));
}

const std::vector<ContactAnchor>& FootContactForce::Anchors(const SimTK::State& state) const {
  return SimTK::Value<std::vector<ContactAnchor>>::downcast(
             forces_.getDiscreteVariable(state, anchors_index_))
      .get();
}

std::vector<ContactAnchor>& FootContactForce::UpdAnchors(SimTK::State& state) const {
  return SimTK::Value<std::vector<ContactAnchor>>::updDowncast(
             forces_.updDiscreteVariable(state, anchors_index_))
      .upd();
}

ContactSample FootContactForce::Sample(const SimTK::State& state, int i) const {
  const ContactSphere& s = spheres_[i];
  const SimTK::MobilizedBody& body = matter_.getMobilizedBody(s.body);
  ContactSample out;
  const Vec3 p_GS = body.findStationLocationInGround(state, s.p_BS);
  double height;
  SimTK::UnitVec3 n_G;
  terrain_->Below(p_GS, &height, &n_G);
  out.penetration = s.radius - height;
  if (out.penetration <= 0) return out;
  // Contact point: middle of the overlap, below the centre along the normal.
  const Vec3 p_GC = p_GS - (s.radius - 0.5 * out.penetration) * n_G;
  out.p_GC = p_GC;
  out.normal_G = n_G;
  const Vec3 p_BC = body.findStationAtGroundPoint(state, p_GC);
  out.p_BC = p_BC;
  const Vec3 v_GC = body.findStationVelocityInGround(state, p_BC);
  const double pen_rate = -(~n_G * v_GC);
  out.velocity_G = v_GC;
  const double k = (4.0 / 3.0) * p_.stiffness * std::sqrt(s.radius);
  const ContactAnchor& a = Anchors(state)[i];
  const double f_el = k * std::pow(out.penetration, 1.5);
  const double c_n = 1.5 * p_.dissipation * f_el;  // N s/m
  const double fn = f_el + c_n * pen_rate;
  if (fn <= 0) return out;  // separating faster than the dissipation allows: no pull
  out.in_contact = true;
  out.normal_force = fn;
  out.normal_damping = c_n;
  const Vec3 v_t = v_GC - (~n_G * v_GC) * n_G;
  out.slip_velocity_G = v_t;

  Vec3 f_t(0);
  const double k_t = fn / p_.stick_length;
  const double c_t = k_t * p_.tangential_time;
  if (a.active) {
    Vec3 stretch = p_GC - a.p_GA;
    stretch -= (~n_G * stretch) * n_G;
    f_t = -k_t * stretch - c_t * v_t;
    out.sliding = a.sliding;
  } else {
    // First touch since the last update: damping only, anchored where it touched.
    f_t = -c_t * v_t;
  }
  const double cap = (out.sliding ? p_.dynamic_friction : p_.static_friction) * fn;
  const double mag = f_t.norm();
  if (mag > cap) {
    f_t *= cap / mag;
    out.capped = true;
  } else {
    out.tangential_damping = c_t;
    out.tangential_stiffness = a.active ? k_t : 0.0;
  }
  out.force_G = fn * n_G + f_t;
  return out;
}

void FootContactForce::calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                                 SimTK::Vector_<Vec3>&, SimTK::Vector&) const {
  if (!apply_) return;
  last_.resize(spheres_.size());
  for (int i = 0; i < NumSpheres(); ++i) {
    const ContactSample& c = last_[i] = Sample(state, i);
    if (!c.in_contact) continue;
    const SimTK::MobilizedBody& body = matter_.getMobilizedBody(spheres_[i].body);
    const Vec3 r = c.p_GC - body.getBodyOriginLocation(state);
    bodyForces[spheres_[i].body] += SimTK::SpatialVec(r % c.force_G, c.force_G);
  }
  last_valid_ = true;
}

SimTK::Real FootContactForce::calcPotentialEnergy(const SimTK::State& state) const {
  double pe = 0;
  if (!apply_) return pe;
  for (const ContactSphere& s : spheres_) {
    const Vec3 p_GS = matter_.getMobilizedBody(s.body).findStationLocationInGround(state, s.p_BS);
    const double d = s.radius - HeightAbove(p_GS);
    if (d > 0) pe += 0.4 * (4.0 / 3.0) * p_.stiffness * std::sqrt(s.radius) * std::pow(d, 2.5);
  }
  return pe;
}

void FootContactForce::ResetAnchors(SimTK::State& state) const {
  for (ContactAnchor& a : UpdAnchors(state)) a = ContactAnchor();
}

bool FootContactForce::AnySliding(const SimTK::State& state) const {
  for (const ContactAnchor& a : Anchors(state))
    if (a.active && a.sliding) return true;
  return false;
}

namespace {

// Whether the slip, taken linear in time from v0 (at the last update) to v1 (now), passed through
// a least speed below `v` strictly inside the interval: slowing at first, speeding up by the end.
// A slip that starts below `v` and grows (a contact breaking away) does not count.
bool SlowedBelowWithin(const Vec3& v0, const Vec3& v1, double v) {
  const Vec3 dv = v1 - v0;
  const double dd = ~dv * dv;
  if (dd <= 0) return false;
  const double s = -(~v0 * dv) / dd;
  return s > 0 && s < 1 && (v0 + s * dv).norm() < v;
}

}  // namespace

void FootContactForce::UpdateAnchors(SimTK::State& state, const std::vector<ContactSample>* samples) const {
  // No allocation on this per-step path: sphere i is sampled (which reads only anchor i) before
  // anchor i changes.
  Require(!samples || int(samples->size()) == NumSpheres(), "UpdateAnchors: one sample per sphere expected");
  std::vector<ContactAnchor>& anchors = UpdAnchors(state);
  for (int i = 0; i < NumSpheres(); ++i) {
    const ContactSample c = samples ? (*samples)[i] : Sample(state, i);
    ContactAnchor& a = anchors[i];
    if (!c.in_contact) {
      a.active = a.sliding = false;
      continue;
    }
    double h;
    SimTK::UnitVec3 n_G;
    terrain_->Below(c.p_GC, &h, &n_G);
    const Vec3 p_surface = c.p_GC + (h * -1.0) * n_G;  // project onto the tangent plane
    if (!a.active) {
      a.active = true;
      a.sliding = false;
      a.p_GA = p_surface;
      continue;
    }
    const double slip = c.slip_velocity_G.norm();
    Vec3 stretch = p_surface - a.p_GA;
    stretch -= (~n_G * stretch) * n_G;
    const double elastic = stretch.norm() / p_.stick_length;  // |k_t s| / F_n
    if (a.sliding && (slip < p_.transition_velocity ||
                      (p_.stick_on_reversal && SlowedBelowWithin(a.slip_G, c.slip_velocity_G, p_.transition_velocity))))
      a.sliding = false;
    else if (!a.sliding && elastic > p_.static_friction) a.sliding = true;
    if (a.sliding) {
      // Drag the anchor to mu_d * stick_length behind the contact point, against the slip
      // (or along the spring if the slip is tiny).
      Vec3 dir = slip > 1e-12 ? Vec3(c.slip_velocity_G / slip) : (elastic > 0 ? Vec3(stretch / stretch.norm()) : Vec3(0));
      a.p_GA = p_surface - p_.dynamic_friction * p_.stick_length * dir;
      a.slip_G = c.slip_velocity_G;
    }
  }
}

}  // namespace gaitlab
