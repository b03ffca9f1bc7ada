"""The gaitlab Python module against the CLI it wraps: the README's example runs (and is the one
in the README, verbatim); simulate gives the same run as `gaitlab simulate` (summary figures equal,
the trajectory equal to the --out CSV's 6 digits, one row per control tick); the runtime equals
`gaitlab runtime`; learning_curve equals the CSV read here; bad input raises gaitlab.Error.
usage: test_python.py GAITLAB_BINARY SOURCE_DIR   (PYTHONPATH holding the built module)"""
import csv
import json
import os
import subprocess
import sys
import tempfile

G, SRC = sys.argv[1], sys.argv[2]
import gaitlab  # noqa: E402
import numpy as np  # noqa: E402

failures = []


def check(name, ok, detail=""):
    print(("PASS " if ok else "FAIL ") + name + ("" if ok else ": " + str(detail)))
    if not ok:
        failures.append(name)


def cli(*args):
    return subprocess.run([G, *args], check=True, capture_output=True, text=True).stdout


# 1. The README's example, verbatim, runs.
example = open(os.path.join(SRC, "test/python/readme_example.py")).read()
check("README shows the example", example.strip() in open(os.path.join(SRC, "README.md")).read())
out = subprocess.run([sys.executable, os.path.join(SRC, "test/python/readme_example.py")], capture_output=True,
                     text=True, env=dict(os.environ))
check("README example runs", out.returncode == 0 and "KP_KFE" in out.stdout, out.stderr[-500:])
print(out.stdout)

with tempfile.TemporaryDirectory() as T:
    # 2. simulate = gaitlab simulate.
    robot = gaitlab.Robot("anymal_b")
    check("Robot", robot.name == "anymal" and abs(robot.mass - json.loads(cli("info", "--robot", "anymal_b", "--json"))["mass"]) < 1e-12
          and len(robot.joints) == 12, (robot.name, robot.mass))
    s, traj = gaitlab.simulate(robot, speed=0.6, duration=3, seed=3)
    c = json.loads(cli("simulate", "--robot", "anymal_b", "--speed", "0.6", "--duration", "3", "--seed", "3",
                       "--out", T + "/run.csv", "--json"))
    same = all(s[k] == c[k] for k in ("mean_speed", "cot", "energy", "max_roll", "pitch_roll_var", "fell"))
    check("simulate summary = CLI", same, {k: (s[k], c[k]) for k in ("mean_speed", "cot")})
    rows = list(csv.DictReader(open(T + "/run.csv")))
    check("one row per tick", traj["t"].shape == (len(rows),) and traj["q"].shape == (len(rows), 12)
          and traj["base"].shape == (len(rows), 6), (traj["t"].shape, len(rows)))
    q_csv = np.array([[float(r["q_" + j]) for j in robot.joints] for r in rows])
    x_csv = np.array([float(r["x"]) for r in rows])
    check("trajectory = CSV", np.allclose(traj["q"], q_csv, rtol=1e-5, atol=1e-6) and
          np.allclose(traj["base"][:, 0], x_csv, rtol=1e-5, atol=1e-6),
          np.abs(traj["q"] - q_csv).max())

    # 3. The runtime = gaitlab runtime.
    rt_path = os.path.join(SRC, "data/robots/hyq/gait_table/runtime.json")
    table = gaitlab.GaitRuntime(rt_path)
    p = table.predict(1.3)
    ref = json.loads(cli("runtime", "--runtime", rt_path, "--speeds", "1.3", "--phase", "2.0", "--json"))[0]
    ok = all(abs(p["mean"][table.names.index(k)] - ref[k]["mean"]) < 1e-12 for k in "HLdfV")
    kp, sd = table.gain("kp", "HFE", 2.0, p)
    check("runtime = CLI", ok and abs(kp - ref["kp_HFE"]["mean"]) < 1e-9 and abs(sd - ref["kp_HFE"]["sd"]) < 1e-9,
          (kp, ref["kp_HFE"]))

    # 4. learning_curve = the CSV.
    cli("learn", "--speed", "1", "--updates", "2", "--rollouts", "4", "--episode", "2.5", "--set", "learn.validate=0",
        "--out", T + "/learn", "--quiet")
    curve = gaitlab.learning_curve(T + "/learn")
    rows = list(csv.DictReader(open(T + "/learn/learning_curve.csv")))
    check("learning_curve = CSV", set(curve) == set(rows[0]) and
          all(np.allclose(curve[k], [float(r[k]) for r in rows]) for k in curve), sorted(curve)[:5])

    # 5. Bad input.
    for name, call, words in (("unknown robot", lambda: gaitlab.Robot("no_such_robot"), "no_such_robot"),
                              ("bad runtime file", lambda: gaitlab.GaitRuntime(T + "/none.json"), "none.json"),
                              ("bad gain kind", lambda: table.gain("kq", "HFE", 0.0, p), "kq")):
        try:
            call()
            check(name, False, "no error")
        except gaitlab.Error as e:
            check(name, words in str(e), str(e))

print(f"{len(failures)} failed")
sys.exit(1 if failures else 0)
