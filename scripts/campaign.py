#!/usr/bin/env python3
"""Generated-robot campaign: N random quadrupeds (scripts/make_quadruped.py, seeds S..S+N-1) each
loaded, stood and trotted at one Froude number with gaitlab's defaults.

Per robot, in order, the first stage that fails names its class:
  load error          `gaitlab info` refuses the URDF
  diverged standing   `gaitlab contact rest` (home pose held by the plant's joint hold, at the
                      robot's derived step) diverges
  unsteady standing   ... or the base still moves faster than 2% of sqrt(g h) at the end
  leg error           `gaitlab simulate` refuses the robot (legs, roles or knees not found)
  diverged trotting   the trot run's integration diverged
  fell trotting       the trot run fell (fall_time in the CSV)
  passed              none of these (speed error and roll/pitch are in the CSV)
The commanded speed is V = sqrt(Fr g h), h = the generator's hip height (HAA above the ground at
its home pose, the controller's start posture); `simulate --froude FR` is used instead where
`gaitlab simulate --help` offers it.

Writes DIR/campaign.csv (one row per robot) and DIR/robots/ (URDF + parameters JSON), prints one
line per robot, the pass rate and the count of each failure class.

usage: campaign.py N [DIR] [--gaitlab BIN] [--froude 0.1] [--duration 10] [--first-seed 1]
                   [--jobs 1] [--check] [--set G.F=V ...]
                   (--check: exit 1 unless every robot passed; --set: passed to the trot runs)
"""
import argparse
import collections
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_quadruped  # noqa: E402

G = 9.81
OPTIONS = tuple(make_quadruped.CHOICES)
COLUMNS = (("seed", "mass", "leg_length", "hip_height") + OPTIONS +
           ("froude", "speed", "class", "stand_status", "stand_base_speed", "fell", "fall_time", "mean_speed",
            "speed_error", "max_roll", "max_pitch", "status", "message"))


def run(cmd):
    """(return code, stdout, last stderr line) of a gaitlab command."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    err = p.stderr.strip().splitlines()
    return p.returncode, p.stdout, err[-1] if err else ""


def one_robot(seed, a, has_froude):
    urdf_text, P = make_quadruped.generate(seed, {})
    base = os.path.join(a.dir, "robots", f"quadruped_{seed}")
    with open(base + ".urdf", "w") as fh:
        fh.write(urdf_text)
    with open(base + ".json", "w") as fh:
        json.dump(P, fh, indent=1)
    urdf = base + ".urdf"
    h = P["hip_height"]
    row = {k: P[k] for k in ("seed", "mass", "leg_length", "hip_height") + OPTIONS}
    row.update(froude=a.froude, speed=min(3.0, math.sqrt(a.froude * G * h)))

    rc, out, err = run([a.gaitlab, "info", "--urdf", urdf, "--json"])
    if rc != 0:
        return dict(row, **{"class": "load error", "message": err})
    # Stand on the robot's derived plant defaults (gait/robot_defaults.h: its stable step and
    # ground), as the trot below does.
    info = json.loads(out)
    plant = (info.get("defaults") or {})
    derived = []
    if plant:
        derived = ["--set", "sim.step=%r" % plant["sim_step"]]
    rc, out, err = run([a.gaitlab, "contact", "rest", "--urdf", urdf, "--json"] + derived)
    if rc != 0:
        return dict(row, **{"class": "load error", "message": err})
    rest = json.loads(out)
    row.update(stand_status=rest["status"], stand_base_speed=rest["base_speed"])
    if rest["status"] != "ok":
        return dict(row, **{"class": "diverged standing"})
    if rest["base_speed"] > 0.02 * math.sqrt(G * h):
        return dict(row, **{"class": "unsteady standing"})

    speed = ["--froude", str(a.froude)] if has_froude else ["--speed", repr(row["speed"])]
    sets = [x for s in a.set for x in ("--set", s)]
    rc, out, err = run([a.gaitlab, "simulate", "--urdf", urdf, *speed, "--duration", str(a.duration), *sets, "--json"])
    if rc != 0:
        return dict(row, **{"class": "leg error", "message": err})
    s = json.loads(out)
    row.update({k: s.get(k) for k in ("fell", "fall_time", "mean_speed", "speed_error", "max_roll", "max_pitch",
                                      "status", "message")})
    if has_froude:
        row["speed"] = s.get("commanded_speed", row["speed"])
    if s["status"] != "ok":
        row["class"] = "diverged trotting"
    elif s["fell"]:
        row["class"] = "fell trotting"
    else:
        row["class"] = "passed"
    return row


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, help="number of robots")
    ap.add_argument("dir", nargs="?", default="campaign", help="output folder (default: campaign)")
    ap.add_argument("--gaitlab", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "gaitlab"))
    ap.add_argument("--froude", type=float, default=0.1, help="Froude number v^2 / (g h) of the trot")
    ap.add_argument("--duration", type=float, default=10.0, help="s of trot per robot")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=1, help="robots run at once")
    ap.add_argument("--check", action="store_true", help="exit 1 unless every robot passed")
    ap.add_argument("--set", action="append", default=[], metavar="GROUP.FIELD=VALUE",
                    help="passed to the trot runs' gaitlab simulate (repeatable), e.g. trot.speed_loop=true")
    a = ap.parse_args(argv)
    if a.n < 1 or a.jobs < 1 or not (a.froude > 0) or not (a.duration > 0):
        ap.error("N and --jobs must be >= 1, --froude and --duration > 0")
    os.makedirs(os.path.join(a.dir, "robots"), exist_ok=True)
    rc, out, _ = run([a.gaitlab, "simulate", "--help"])
    if rc != 0:
        sys.exit(f"campaign: cannot run '{a.gaitlab} simulate --help'")
    has_froude = "--froude" in out

    seeds = range(a.first_seed, a.first_seed + a.n)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda s: one_robot(s, a, has_froude), seeds))
    with open(os.path.join(a.dir, "campaign.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    for r in rows:
        extra = f" at {r['fall_time']:.2f} s" if r.get("fall_time") is not None and r.get("fell") else ""
        print(f"seed {r['seed']:4d} {r['mass']:7.2f} kg {r['knees']:8s} {r['naming']:8s} {r['class']}{extra}"
              + (f": {r['message']}" if r.get("message") else ""))
    classes = collections.Counter(r["class"] for r in rows)
    passed = classes.get("passed", 0)
    print(f"pass rate: {passed}/{len(rows)} = {100.0 * passed / len(rows):.0f}% at Fr = {a.froude} for "
          f"{a.duration:g} s ({'--froude' if has_froude else '--speed sqrt(Fr g h)'})")
    print("classes: " + ", ".join(f"{k} {v}" for k, v in classes.most_common()))
    return 0 if not a.check or passed == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
