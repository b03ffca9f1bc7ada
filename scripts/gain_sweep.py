#!/usr/bin/env python3
"""The cost along one impedance direction: scale every joint gain of learned policies uniformly
(KP x s, KD x sqrt(s), so each joint's damping ratio is kept) and score each scaled policy with
`gaitlab evaluate --direct` (20 s per speed, cost weights normalised on the RCF default there,
RCF = 6, as in group_study.py).

It answers "does a softer (or stiffer) impedance pay on this plant and cost?" without learning:
if a uniform softening already lowers the total, the gains can pay and a search that misses it is
too timid; if every scale is worse, the cost does not reward compliance.

usage: gain_sweep.py --runs DIR [--base wcpg] [--speeds 0.5,1.0,1.5] [--seeds 1,2,3]
                     [--scales 0.4,0.6,0.8,1,1.25,1.6] [--gaitlab BIN] [--robot hyq] [--model M]
                     [--out gain_sweep_out]

DIR is a group study's output (DIR/runs/speed_V/BASE_seedS/policy.json).  Finished scores are
kept in OUT (one JSON per seed and scale), so an interrupted sweep continues.  Prints a Markdown
table of the total per scale (mean +- sd over seeds, with the falls) and writes OUT/sweep.json
and OUT/sweep.png (every seed's total against the scale, the median joined per speed; totals
above the RCF's 6 and falls leave the plot at its top).
"""
import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys

from study_util import run_gaitlab, write_json_atomic

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def scaled_policy(path, s):
    p = json.load(open(path))
    g = p["gains"]
    for j in ("haa", "hfe", "kfe"):
        g["kp_" + j] = [x * s for x in g["kp_" + j]]
        g["kd_" + j] = [x * math.sqrt(s) for x in g["kd_" + j]]
    return p


def score(a, speeds, seed, s):
    key = "%s_seed%d_s%.3f" % (a.base, seed, s)
    result = os.path.join(a.out, key + ".json")
    if os.path.exists(result):
        return json.load(open(result))
    direct = os.path.join(a.out, "policies", key)
    for v in speeds:
        src = os.path.join(a.runs, "runs", "speed_%.2f" % v, "%s_seed%d" % (a.base, seed), "policy.json")
        if not os.path.exists(src):
            raise SystemExit("gain_sweep: no policy %s" % src)
        d = os.path.join(direct, "speed_%.2f" % v)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "policy.json"), "w") as fh:
            json.dump(scaled_policy(src, s), fh)
    cmd = [a.gaitlab, "evaluate", "--robot", a.robot, "--model", a.model, "--speeds", ",".join(map(str, speeds)),
           "--direct", direct, "--threads", str(a.threads), "--json"]
    out = {"%.2f" % x["speed"]: {"cost": x["cost"], "fell": x["summary"]["fell"]}
           for x in json.loads(run_gaitlab(cmd, "gain_sweep"))["results"] if x["label"] == "direct"}
    write_json_atomic(result, out)
    print("scored %s" % key, file=sys.stderr, flush=True)
    return out


def plot(a, speeds, seeds, scales, res):
    """Each seed's total against the scale, per speed, the median over seeds joined (gnuplot)."""
    if not shutil.which("gnuplot"):
        print("gain_sweep: gnuplot not found: no sweep.png", file=sys.stderr)
        return
    dat = os.path.join(a.out, "sweep.dat")
    with open(dat, "w") as fh:
        fh.write("# scale " + " ".join("median_%.2f %s" % (v, " ".join("seed%d_%.2f" % (s, v) for s in seeds)) for v in speeds) + "\n")
        for sc in scales:
            row = []
            for v in speeds:
                tot = [res[(seed, sc)]["%.2f" % v]["cost"]["total"] for seed in seeds]
                row += [statistics.median(tot)] + tot
            fh.write("%g %s\n" % (sc, " ".join("%.6g" % x for x in row)))
    png = os.path.join(a.out, "sweep.png")
    w = 1 + len(seeds)
    plots = []
    for i, v in enumerate(speeds):
        col = 2 + i * w
        plots.append("'%s' using 1:%d with linespoints lw 2 lc %d title '%.2f m/s (median)'" % (dat, col, i + 1, v))
        plots += ["'%s' using 1:%d with points pt 7 ps 0.6 lc %d notitle" % (dat, col + 1 + k, i + 1) for k in range(len(seeds))]
    script = ("set terminal pngcairo size 900,520; set output '%s'; set logscale x; set xrange [%g:%g]; set xtics (%s);"
              "set xlabel 'joint gains x s (KP x s, KD x sqrt s)'; set ylabel 'total cost (RCF = 6), each seed';"
              "set yrange [2.5:6.5]; set key top left; set grid;"
              "set title 'Cost along the softening direction (%s, scaled %s policies)'; plot %s"
              % (png, min(scales) * 0.9, max(scales) * 1.1, ", ".join("'%g' %g" % (x, x) for x in scales), a.robot, a.base, ", ".join(plots)))
    subprocess.run(["gnuplot", "-e", script], check=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", required=True, help="a group study's output folder")
    ap.add_argument("--base", default="wcpg", help="which runs' policies to scale (wcpg, gains, both)")
    ap.add_argument("--gaitlab", default=os.path.join(ROOT, "build", "gaitlab"))
    ap.add_argument("--robot", default="hyq")
    ap.add_argument("--model", help="speed model for evaluate (default: the robot's shipped gait table's)")
    ap.add_argument("--speeds", default="0.5,1.0,1.5")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--scales", default="0.4,0.6,0.8,1,1.25,1.6")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default="gain_sweep_out")
    a = ap.parse_args()
    if a.model is None:
        a.model = os.path.join(ROOT, "data", "robots", a.robot, "gait_table", "model.json")
    speeds = [float(x) for x in a.speeds.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    scales = [float(x) for x in a.scales.split(",")]
    if not all(s > 0 for s in scales):
        raise SystemExit("gain_sweep: --scales must be positive")
    os.makedirs(a.out, exist_ok=True)
    res = {(seed, s): score(a, speeds, seed, s) for seed in seeds for s in scales}
    table = []
    print("| joint gains × s (KD × √s) | " + " | ".join("%.2f m/s: total, falls" % v for v in speeds) + " |")
    print("|---|" + "---|" * len(speeds))
    for s in scales:
        row = {"scale": s}
        cells = []
        for v in speeds:
            k = "%.2f" % v
            tot = [res[(seed, s)][k]["cost"]["total"] for seed in seeds]
            falls = sum(res[(seed, s)][k]["fell"] for seed in seeds)
            m, sd = statistics.mean(tot), (statistics.stdev(tot) if len(tot) > 1 else 0.0)
            row[k] = {"totals": tot, "mean": m, "sd": sd, "falls": falls}
            cells.append("%.3f ± %.3f, %d" % (m, sd, falls) if falls == 0 else "%.1f ± %.1f, **%d**" % (m, sd, falls))
        table.append(row)
        print("| %.2f | %s |" % (s, " | ".join(cells)))
    write_json_atomic(os.path.join(a.out, "sweep.json"), {"base": a.base, "seeds": seeds, "speeds": speeds, "rows": table}, indent=1)
    plot(a, speeds, seeds, scales, res)


if __name__ == "__main__":
    main()
