#!/usr/bin/env python3
"""Compares stress scores of policies learned nominally and with --randomize (issue: learned to
survive). Each group is a list of `gaitlab stress --json` files (one per seed), with, optionally,
`gaitlab evaluate --json` files giving each policy's undisturbed cost (label "direct").

  python3 scripts/robust_compare.py --nominal n1.json n2.json n3.json --robust r1.json r2.json r3.json \
      [--nominal-eval e1.json ...] [--robust-eval ...] [--out compare.md]

Per scenario: mean +- sd over seeds of each group, and whether the robust group is better by more
than the seeds' spread: |mean_r - mean_n| > sd_r + sd_n in the scenario's better direction (higher
levels survived; lower for friction, ground stiffness and torque limit, whose scores are the
lowest level survived). A score at its range's end counts as that level (a lower bound)."""
import argparse
import json
import statistics

def scores(path):
    """scenario -> (level, lower is better): lower for a range that runs from a high easy end to a
    low hard one (friction, ground stiffness, torque limit)."""
    d = json.load(open(path))
    return {s["scenario"]: (s["level"], s["range"][1] < s["range"][0]) for s in d["scores"]}


def cost(path):
    d = json.load(open(path))
    return next(r["cost"]["total"] for r in d["results"] if r["label"] == "direct")


def mean_sd(xs):
    return statistics.mean(xs), (statistics.stdev(xs) if len(xs) > 1 else 0.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nominal", nargs="+", required=True)
    ap.add_argument("--robust", nargs="+", required=True)
    ap.add_argument("--nominal-eval", nargs="*", default=[])
    ap.add_argument("--robust-eval", nargs="*", default=[])
    ap.add_argument("--out")
    a = ap.parse_args()
    n = [scores(p) for p in a.nominal]
    r = [scores(p) for p in a.robust]
    lines = ["| scenario | nominal (mean ± sd) | robust (mean ± sd) | robust better by more than the spread |",
             "|---|---|---|---|"]
    better = 0
    for sc in n[0]:
        ln = [x[sc][0] for x in n]
        lr = [x[sc][0] for x in r]
        (mn, sn), (mr, sr) = mean_sd(ln), mean_sd(lr)
        gain = (mn - mr) if n[0][sc][1] else (mr - mn)
        ok = gain > sn + sr
        better += ok
        fmt = lambda m, s, xs: "%.4g ± %.2g (%s)" % (m, s, ", ".join("%.4g" % v for v in xs))
        lines.append("| %s | %s | %s | %s |" % (sc, fmt(mn, sn, ln), fmt(mr, sr, lr),
                                               "**yes**" if ok else ("worse" if gain < -(sn + sr) else "no")))
    lines.append("")
    lines.append("Scores better by more than the seeds' spread: **%d**." % better)
    if a.nominal_eval and a.robust_eval:
        cn = [cost(p) for p in a.nominal_eval]
        cr = [cost(p) for p in a.robust_eval]
        (mn, sn), (mr, sr) = mean_sd(cn), mean_sd(cr)
        lines.append("Undisturbed cost (20 s, RCF = 6): nominal %.3f ± %.3f (%s), robust %.3f ± %.3f (%s): %+.1f%%."
                     % (mn, sn, ", ".join("%.3f" % c for c in cn), mr, sr, ", ".join("%.3f" % c for c in cr),
                        100 * (mr / mn - 1)))
    text = "\n".join(lines) + "\n"
    if a.out:
        open(a.out, "w").write(text)
    print(text, end="")


main()
