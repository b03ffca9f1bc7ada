#!/usr/bin/env python3
"""PI2, PI2-CMA and CMA-ES on the same trot learning problem and rollout budget: per speed, seed
and optimiser (`gaitlab learn --set learn.optimizer=...`, everything else default), the noiseless
total cost of the mean after 10, 25 and 50 updates (learning_curve.csv; every run starts from the
RCF default, whose cost is normalised to 6, so the curves are comparable), as mean +- sd over the
seeds, in Markdown, optimizers.json and a plot of the learning curves with their spread.

usage: optimizer_study.py [--gaitlab BIN] [--robot hyq] [--speeds 1.0] [--seeds 1,2,3]
                          [--optimizers pi2,pi2_cma,cmaes] [--updates 50] [--checkpoints 10,25,50]
                          [--out optimizer_study] [--jobs 1] [--threads 0] [--set KEY=VALUE ...]

Finished runs (learn.json present) are kept and checkpointed ones resumed.
"""
import argparse
import concurrent.futures
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys

from study_util import run_gaitlab

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def learn(a, v, seed, optimizer):
    out = os.path.join(a.out, "speed_%.2f" % v, "%s_seed%d" % (optimizer, seed))
    if not os.path.exists(os.path.join(out, "learn.json")):
        cmd = [a.gaitlab, "learn", "--robot", a.robot, "--speed", str(v), "--seed", str(seed), "--quiet",
               "--updates", str(a.updates), "--threads", str(a.threads), "--out", out,
               "--set", "learn.optimizer=" + optimizer]
        for s in a.set:
            cmd += ["--set", s]
        if os.path.exists(os.path.join(out, "checkpoint.json")):
            cmd.append("--resume")
        print("learning " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
        run_gaitlab(cmd, "optimizer_study")
    with open(os.path.join(out, "learning_curve.csv")) as fh:
        return {int(r["update"]): float(r["total"]) for r in csv.DictReader(fh)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaitlab", default=os.path.join(ROOT, "build", "gaitlab"))
    ap.add_argument("--robot", default="hyq")
    ap.add_argument("--speeds", default="1.0")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--optimizers", default="pi2,pi2_cma,cmaes")
    ap.add_argument("--updates", type=int, default=50)
    ap.add_argument("--checkpoints", default="10,25,50")
    ap.add_argument("--out", default="optimizer_study")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    speeds = [float(x) for x in a.speeds.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    optimizers = a.optimizers.split(",")
    marks = [int(x) for x in a.checkpoints.split(",") if int(x) <= a.updates]
    os.makedirs(a.out, exist_ok=True)
    runs = [(v, s, o) for v in speeds for s in seeds for o in optimizers]
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        curves = dict(zip(runs, ex.map(lambda r: learn(a, *r), runs)))

    rows = []
    print("| speed m/s | optimiser | " + " | ".join("cost after %d updates" % m for m in marks) + " |")
    print("|---|---|" + "---|" * len(marks))
    for v in speeds:
        for o in optimizers:
            row = {"speed": v, "optimizer": o, "seeds": seeds}
            cells = []
            for m in marks:
                xs = [curves[(v, s, o)][m] for s in seeds]
                mean, sd = statistics.mean(xs), statistics.stdev(xs) if len(xs) > 1 else 0.0
                row["after_%d" % m] = {"mean": mean, "sd": sd, "values": xs}
                cells.append("%.3f ± %.3f" % (mean, sd))
            rows.append(row)
            print("| %.2f | %s | %s |" % (v, o, " | ".join(cells)))
    with open(os.path.join(a.out, "optimizers.json"), "w") as fh:
        json.dump({"robot": a.robot, "updates": a.updates, "rows": rows,
                   "curves": [{"speed": v, "seed": s, "optimizer": o, "total": [c[u] for u in sorted(c)]}
                              for (v, s, o), c in curves.items()]}, fh, indent=1)
    plot(a, speeds, seeds, optimizers, curves)


def plot(a, speeds, seeds, optimizers, curves):
    """Mean learning curve per optimiser with a band of +- one sd over the seeds (gnuplot)."""
    if not shutil.which("gnuplot"):
        print("gnuplot not found: no optimizers.png", file=sys.stderr)
        return
    for v in speeds:
        dat = os.path.join(a.out, "speed_%.2f" % v, "curves.dat")
        with open(dat, "w") as fh:
            for o in optimizers:
                fh.write("# %s\n" % o)
                for u in sorted(curves[(v, seeds[0], o)]):
                    xs = [curves[(v, s, o)][u] for s in seeds]
                    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
                    m = statistics.mean(xs)
                    fh.write("%d %.6g %.6g %.6g\n" % (u, m, m - sd, m + sd))
                fh.write("\n\n")
        png = os.path.join(a.out, "optimizers_%.2f.png" % v)
        plots = []
        for i, o in enumerate(optimizers):
            plots.append("'%s' index %d using 1:3:4 with filledcurves fs transparent solid 0.2 lc %d notitle" % (dat, i, i + 1))
            plots.append("'%s' index %d using 1:2 with lines lw 2 lc %d title '%s'" % (dat, i, i + 1, o))
        script = ("set terminal pngcairo size 900,520 noenhanced; set output '%s'; set xlabel 'update';"
                  "set ylabel 'noiseless total cost (RCF = 6), mean ± sd over %d seeds';"
                  "set title '%s at %.2f m/s'; set key top right; plot %s" % (png, len(seeds), a.robot, v, ", ".join(plots)))
        subprocess.run(["gnuplot", "-e", script], check=False)
        print("wrote " + png, file=sys.stderr)


if __name__ == "__main__":
    main()
