import gaitlab

robot = gaitlab.Robot("hyq")                         # a robot folder of data/robots, or a URDF path
summary, traj = gaitlab.simulate(robot, speed=1.0, duration=4)
print(f"{robot.name}: {summary['mean_speed']:.3f} m/s, CoT {summary['cot']:.3f}, "
      f"{traj['q'].shape[0]} ticks x {traj['q'].shape[1]} joints")

table = gaitlab.GaitRuntime(gaitlab.data_dir() + "/robots/hyq/gait_table/runtime.json")
q = table.predict(1.3)                               # every WCPG and gain parameter, with its sd
f = q["mean"][table.names.index("f")]
kp, sd = table.gain("kp", "KFE", 1.0, q)             # stance knee stiffness at phase 1 rad
print(f"at 1.3 m/s: f = {f:.3f} Hz, KP_KFE(1 rad) = {kp:.1f} +- {sd:.1f} Nm/rad")
