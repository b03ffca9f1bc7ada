// A robot controller's loop on the gait-table runtime alone (the README's example): the WCPG
// parameters and the impedance schedule at the commanded speed, every 1 ms tick.
#include <cmath>
#include <cstdio>

#include "learn/runtime/gait_runtime.h"

int main() {
  using namespace gaitlab::runtime;
  const GaitRuntime table = GaitRuntime::Load(std::string(GAITLAB_DATA) + "/robots/hyq/gait_table/runtime.json");
  GaitQuery q = table.NewQuery();  // allocates once, before the loop
  double phase = 0, kp_sum = 0;
  for (int tick = 0; tick < 1000; ++tick) {  // 1 s at 1 kHz, speeding up from 0.5 to 1.5 m/s
    const double speed = 0.5 + 1e-3 * tick;
    table.Predict(speed, &q);                 // no allocation, fixed work
    phase = std::fmod(phase + 2 * M_PI * q.Wcpg(kF) * 1e-3, 2 * M_PI);
    double sd;
    const double kp_kfe = table.Gain(q, kKp, kKfe, phase, &sd);
    kp_sum += kp_kfe;
    if (tick % 250 == 0)
      std::printf("t %.3f s  v %.2f m/s  f %.3f Hz  d %.3f  KP_KFE %.1f +- %.1f Nm/rad\n", 1e-3 * tick, speed,
                  q.Wcpg(kF), q.Wcpg(kD), kp_kfe, sd);
  }
  return std::isfinite(kp_sum) && kp_sum > 0 ? 0 : 1;
}
