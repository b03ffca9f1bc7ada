#!/usr/bin/env python3
"""What each parameter group learns: per speed and seed, PI2 learns

  wcpg   the WCPG set alone, for the WCPG schedule (learn.wcpg_updates updates), RCF gains held;
  gains  the gains alone, for `--updates` updates, starting from (and holding) that run's WCPG;
  both   both sets as `gaitlab learn` does by default (WCPG for the schedule, gains throughout);
  sequential (opt-in, --groupings): one run, the WCPG for its schedule, then the gains for
         `--updates` more with their own fresh noise schedule (learn.gain_start);

then scores every final policy with `gaitlab evaluate --direct` (one run of `--duration` s per
speed, cost weights normalised on the RCF default there, so that it scores 6) and reports every
cost term as mean +- sd over the seeds, as Markdown, JSON and a PNG (gnuplot).

usage: group_study.py [--gaitlab BIN] [--robot hyq] [--speeds 0.5,1.0,1.5] [--seeds 1,2,3]
                      [--updates 50] [--wcpg-updates 25] [--out study_out] [--jobs 1] [--threads 0]
                      [--duration 20] [--set KEY=VALUE ...]

Finished runs (learn.json present) are kept and a run with a checkpoint is resumed, so an
interrupted study continues where it stopped when started again with the same arguments.
"""
import argparse
import concurrent.futures
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import threading

from study_util import run_gaitlab, write_json_atomic

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GROUPINGS = ["wcpg", "gains", "both"]
TERMS = ["total", "speed", "torques", "energy", "pitch_roll", "joint_limits", "control"]
lock = threading.Lock()


def log(msg):
    with lock:
        print(msg, file=sys.stderr, flush=True)


def speed_dir(v):
    return "speed_%.2f" % v


def learn(a, v, seed, grouping):
    out = os.path.join(a.out, "runs", speed_dir(v), "%s_seed%d" % (grouping, seed))
    if os.path.exists(os.path.join(out, "learn.json")):
        return out
    cmd = [a.gaitlab, "learn", "--robot", a.robot, "--speed", str(v), "--seed", str(seed), "--quiet",
           "--threads", str(a.threads), "--out", out, "--set", "learn.wcpg_updates=%d" % a.wcpg_updates]
    for s in a.set:
        cmd += ["--set", s]
    if grouping == "wcpg":
        cmd += ["--groups", "wcpg", "--updates", str(a.wcpg_updates)]
    elif grouping == "gains":
        base = os.path.join(a.out, "runs", speed_dir(v), "wcpg_seed%d" % seed, "policy.json")
        cmd += ["--groups", "gains", "--updates", str(a.updates), "--params", base]
    elif grouping == "sequential":
        cmd += ["--groups", "wcpg,gains", "--updates", str(a.wcpg_updates + a.updates),
                "--set", "learn.gain_start=%d" % a.wcpg_updates]
    else:
        cmd += ["--groups", "wcpg,gains", "--updates", str(a.updates)]
    if os.path.exists(os.path.join(out, "checkpoint.json")):
        cmd.append("--resume")
    log("learning %s" % " ".join(cmd[1:]))
    run_gaitlab(cmd, "group_study")
    return out


def chain(a, v, seed):
    """The runs of one (speed, seed): wcpg first, then gains (on it), both and sequential."""
    for g in GROUPINGS:
        learn(a, v, seed, g)


def evaluate(a, speeds, seed, grouping):
    """One `gaitlab evaluate --direct` over the speeds for this grouping and seed."""
    direct = os.path.join(a.out, "eval", "%s_seed%d" % (grouping, seed))
    result = direct + ".json"
    if os.path.exists(result):
        return json.load(open(result))
    for v in speeds:
        d = os.path.join(direct, speed_dir(v))
        os.makedirs(d, exist_ok=True)
        shutil.copyfile(os.path.join(a.out, "runs", speed_dir(v), "%s_seed%d" % (grouping, seed), "policy.json"),
                        os.path.join(d, "policy.json"))
    cmd = [a.gaitlab, "evaluate", "--robot", a.robot, "--model", a.model, "--speeds", ",".join(map(str, speeds)),
           "--direct", direct, "--duration", str(a.duration), "--threads", str(a.threads), "--json"]
    for s in a.set:
        if not s.startswith("learn."):
            cmd += ["--set", s]
    out = json.loads(run_gaitlab(cmd, "group_study"))
    write_json_atomic(result, out)
    return out


def mean_sd(xs):
    return (statistics.mean(xs), statistics.stdev(xs) if len(xs) > 1 else 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaitlab", default=os.path.join(ROOT, "build", "gaitlab"))
    ap.add_argument("--robot", default="hyq")
    ap.add_argument("--model", help="speed model for evaluate (default: the robot's shipped gait table's)")
    ap.add_argument("--speeds", default="0.5,1.0,1.5")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--updates", type=int, default=50)
    ap.add_argument("--wcpg-updates", type=int, default=25)
    ap.add_argument("--duration", type=float, default=20)
    ap.add_argument("--out", default="study_out")
    ap.add_argument("--jobs", type=int, default=1, help="learning runs at once (each with --threads threads)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], help="passed to every learn (and, unless learn.*, evaluate)")
    ap.add_argument("--groupings", default="wcpg,gains,both", help="of wcpg, gains, both, sequential")
    a = ap.parse_args()
    global GROUPINGS
    asked = [g for g in a.groupings.split(",") if g]
    bad = [g for g in asked if g not in ("wcpg", "gains", "both", "sequential")]
    GROUPINGS = [g for g in ("wcpg", "gains", "both", "sequential") if g in asked]  # wcpg before gains
    if bad or ("gains" in GROUPINGS and "wcpg" not in GROUPINGS):
        raise SystemExit("group_study: --groupings must be of wcpg, gains, both, sequential (gains needs wcpg)")
    a.model = a.model or os.path.join(ROOT, "data", "robots", a.robot, "gait_table", "model.json")
    speeds = [float(x) for x in a.speeds.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    os.makedirs(a.out, exist_ok=True)

    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        for f in [ex.submit(chain, a, v, s) for v in speeds for s in seeds]:
            f.result()
    log("scoring the final policies (%g s per speed)" % a.duration)
    scores = {}  # (grouping, seed) -> {speed: cost dict}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        futs = {(g, s): ex.submit(evaluate, a, speeds, s, g) for g in GROUPINGS for s in seeds}
        for key, f in futs.items():
            res = f.result()["results"]
            scores[key] = {r["speed"]: dict(r["cost"], cot=r["summary"]["cot"], speed_error=r["summary"]["speed_error"],
                                            fell=r["summary"]["fell"]) for r in res if r["label"] == "direct"}
            scores[("rcf", key[1])] = {r["speed"]: dict(r["cost"], cot=r["summary"]["cot"],
                                                        speed_error=r["summary"]["speed_error"],
                                                        fell=r["summary"]["fell"]) for r in res if r["label"] == "rcf"}

    # Per speed and grouping: every term as mean +- sd over the seeds; and the learned stiffness.
    table = []
    cols = TERMS + ["speed_error", "cot"]
    print("| speed m/s | learned | " + " | ".join(cols) + " | falls |")
    print("|---|---|" + "---|" * len(cols) + "---|")
    for v in speeds:
        for g in ["rcf"] + GROUPINGS:
            row = {"speed_mps": v, "grouping": g, "seeds": seeds}
            cells = []
            for c in cols:
                xs = [scores[(g, s)][v][c] for s in seeds]
                m, sd = mean_sd(xs)
                row["cost_" + c if c in TERMS else c] = {"mean": m, "sd": sd, "values": xs}
                cells.append(("%.1f ± %.1f%%" % (100 * m, 100 * sd)) if c == "speed_error" else ("%.3f ± %.3f" % (m, sd)))
            row["falls"] = sum(bool(scores[(g, s)][v]["fell"]) for s in seeds)
            table.append(row)
            label = "none (RCF)" if g == "rcf" else {"wcpg": "WCPG only", "gains": "gains only, on the WCPG-only run",
                                                     "both": "WCPG + gains",
                                                     "sequential": "WCPG, then gains (gain_start)"}[g]
            print("| %.2f | %s | %s | %d |" % (v, label, " | ".join(cells), row["falls"]))
    # What the gains add: total(wcpg) - total(both), per seed, and its mean +- sd.
    # Paired per seed: the gains-only run starts from that seed's WCPG-only policy.
    print()
    print("| speed m/s | what the gains add | total(WCPG only) − total(that), per seed | mean ± sd |")
    print("|---|---|---|---|")
    gain_effect = []
    for other, label in (("gains", "gains learned on the WCPG-only policy"), ("both", "WCPG + gains (default run)"),
                         ("sequential", "WCPG, then gains (gain_start)")):
        for v in (speeds if "wcpg" in GROUPINGS and other in GROUPINGS else []):
            d = [scores[("wcpg", s)][v]["total"] - scores[(other, s)][v]["total"] for s in seeds]
            m, sd = mean_sd(d)
            gain_effect.append({"speed": v, "versus": other, "values": d, "mean": m, "sd": sd})
            print("| %.2f | %s | %s | %.3f ± %.3f |" % (v, label, ", ".join("%.3f" % x for x in d), m, sd))
    # Learned mean stiffness (learn.json's mean_stiffness) per grouping.
    stiff = {}
    for v in speeds:
        for g in GROUPINGS:
            for s in seeds:
                lj = json.load(open(os.path.join(a.out, "runs", speed_dir(v), "%s_seed%d" % (g, s), "learn.json")))
                stiff.setdefault((v, g), []).append(lj.get("mean_stiffness"))
    # Is the learned stance softer than the RCF's (the seed's Fig. 5)?  Phase-averaged stance and
    # swing stiffness of each joint: the RCF's (update 0 of the run; the gains start there in every
    # grouping) and the learned one, mean +- sd over the seeds, with the change in %.
    print()
    print("| speed m/s | learned | joint | stance: RCF → learned (Nm/rad) | change | swing: RCF → learned | change |")
    print("|---|---|---|---|---|---|---|")
    stiffness_rows = []
    for v in speeds:
        for g in [g for g in GROUPINGS if g != "wcpg"]:
            runs = stiff[(v, g)]
            last = str(max(int(k) for k in runs[0]))
            for joint in ("HAA", "HFE", "KFE"):
                row = {"speed": v, "grouping": g, "joint": joint}
                cells = []
                for phase in ("stance", "swing"):
                    rcf = statistics.mean(r["0"][joint][phase] for r in runs)
                    learned = [r[last][joint][phase] for r in runs]
                    m, sd = mean_sd(learned)
                    change = [100 * (x / r["0"][joint][phase] - 1) for x, r in zip(learned, runs)]
                    cm, csd = mean_sd(change)
                    row[phase] = {"rcf": rcf, "learned_mean": m, "learned_sd": sd, "change_pct": change}
                    cells += ["%.1f → %.1f ± %.1f" % (rcf, m, sd), "%+.1f ± %.1f%%" % (cm, csd)]
                stiffness_rows.append(row)
                print("| %.2f | %s | %s | %s |" % (v, g, joint, " | ".join(cells)))
    with open(os.path.join(a.out, "study.json"), "w") as fh:
        json.dump({"robot": a.robot, "speeds": speeds, "seeds": seeds, "updates": a.updates,
                   "wcpg_updates": a.wcpg_updates, "duration": a.duration, "rows": table, "gain_effect": gain_effect,
                   "mean_stiffness": [{"speed": v, "grouping": g, "per_seed": x} for (v, g), x in stiff.items()],
                   "stiffness": stiffness_rows},
                  fh, indent=1)
    plot(a, speeds, table)


def plot(a, speeds, table):
    """Bars of the total cost per speed and grouping with the seeds' sd (gnuplot, if installed)."""
    if not shutil.which("gnuplot"):
        log("gnuplot not found: no study.png")
        return
    dat = os.path.join(a.out, "study.dat")
    groups = ["rcf"] + GROUPINGS
    names = {"wcpg": "WCPG only", "gains": "gains only (on WCPG)", "both": "WCPG + gains", "sequential": "WCPG, then gains"}
    with open(dat, "w") as fh:
        fh.write("# speed " + " ".join("%s_mean %s_sd" % (g, g) for g in groups) + "\n")
        for v in speeds:
            vals = []
            for g in groups:
                r = next(r for r in table if r["speed_mps"] == v and r["grouping"] == g)
                vals += [r["cost_total"]["mean"], r["cost_total"]["sd"]]
            fh.write("%.2f %s\n" % (v, " ".join("%.6g" % x for x in vals)))
    png = os.path.join(a.out, "study.png")
    titles = ["RCF default"] + [names[g] for g in GROUPINGS]
    script = ("set terminal pngcairo size 900,520; set output '%s'; set style data histograms;"
              "set style histogram errorbars gap 1 lw 1; set style fill solid 0.6 border -1;"
              "set ylabel 'total cost (RCF = 6), mean ± sd over seeds'; set xlabel 'speed (m/s)';"
              "set yrange [0:*]; set key outside bottom center horizontal; set title 'What each parameter group learns (%s)';"
              "plot " % (png, a.robot) +
              ", ".join("'%s' using %d:%d:xtic(1) title '%s'" % (dat, 2 + 2 * i, 3 + 2 * i, t) for i, t in enumerate(titles)))
    subprocess.run(["gnuplot", "-e", script], check=False)
    log("wrote %s, %s" % (png, os.path.join(a.out, "study.json")))


if __name__ == "__main__":
    main()
