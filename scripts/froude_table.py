#!/usr/bin/env python3
"""The robot x Froude-number table of the README: for each robot and Fr, a 10 s trot on the
derived defaults and on the robot's shipped gait table (data/robots/<name>/gait_table/), with the
commanded speed, mean speed, speed error, max |roll| / |pitch|, cost of transport and falls.

usage: froude_table.py [--gaitlab BIN] [--robots hyq,anymal_b,solo12] [--froude 0.02,0.1,0.3]
                       [--duration 10] [--json OUT] [--set G.F=V ...]
Prints a Markdown table. Every run is one `gaitlab simulate --robot R --froude FR [--table T] --json`.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(a, robot, fr, table):
    cmd = [a.gaitlab, "simulate", "--robot", robot, "--froude", str(fr), "--duration", str(a.duration), "--json"]
    cmd += [x for s in a.set for x in ("--set", s)]
    if table:
        cmd += ["--table", table]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr or p.stdout).strip().splitlines()[-1]}
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gaitlab", default=os.path.join(ROOT, "build", "gaitlab"))
    ap.add_argument("--robots", default="hyq,anymal_b,solo12")
    ap.add_argument("--froude", default="0.02,0.1,0.3")
    ap.add_argument("--duration", type=float, default=10)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json")
    ap.add_argument("--set", action="append", default=[], metavar="GROUP.FIELD=VALUE",
                    help="passed to every gaitlab simulate (repeatable), e.g. trot.speed_loop=true")
    a = ap.parse_args()
    jobs = []
    for robot in a.robots.split(","):
        table = os.path.join(ROOT, "data", "robots", robot, "gait_table", "gait_table.json")
        for fr in [float(x) for x in a.froude.split(",")]:
            jobs.append((robot, fr, "defaults", None))
            if os.path.exists(table):
                jobs.append((robot, fr, "learned table", table))
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda j: run(a, j[0], j[1], j[3]), jobs))
    print("| robot | Fr | policy | commanded m/s | mean m/s | speed error | max roll / pitch rad | CoT | fall |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = []
    for (robot, fr, label, _), r in zip(jobs, results):
        rows.append(dict(r, robot=robot, froude=fr, policy=label))
        if "error" in r:
            print(f"| {robot} | {fr} | {label} | error: {r['error']} |||||")
            continue
        fall = f"at {r['fall_time']:.2f} s" if r["fell"] else "no"
        print(f"| {robot} | {fr} | {label} | {r['speed']:.3f} | {r['mean_speed']:.3f} | {100 * r['speed_error']:.1f}% "
              f"| {r['max_roll']:.3f} / {r['max_pitch']:.3f} | {r['cot']:.2f} | {fall} |")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    sys.exit(main())
