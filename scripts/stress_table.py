#!/usr/bin/env python3
"""Markdown table of `gaitlab stress` scores: one row per scenario, one column per speed, each cell
"RCF default / learned / generalised" (as in the README's stress tables).

  python3 scripts/stress_table.py data/robots/anymal_b/studies stress_0.40 stress_0.80 stress_1.20

Each STUDY folder holds learned/stress.json (run with --reference, which gives the RCF's scores)
and generalised/stress.json. A score that survives the whole range is written ">= level"
(or "<= level" for friction, ground stiffness and torque limit, whose scores are the lowest
level survived); one that fails the first step above the undisturbed level is written
"< that step"."""
import json
import os
import sys

def cell(score):
    v = score["level"]
    if v == 0 and score.get("failed_at") is not None:
        return f"< {score['failed_at']:.3g}"  # failed the first level above the undisturbed one
    text = f"{v:.3g}"
    if score.get("survives_range"):
        lower_is_better = score["range"][1] < score["range"][0]  # friction, stiffness, torque limit
        text = ("≤ " if lower_is_better else "≥ ") + text
    return text


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: stress_table.py DIR STUDY [STUDY ...]")
    root, studies = sys.argv[1], sys.argv[2:]
    columns, order, units = [], [], {}
    for st in studies:
        learned = json.load(open(os.path.join(root, st, "learned", "stress.json")))
        general = json.load(open(os.path.join(root, st, "generalised", "stress.json")))
        if "reference" not in learned:
            sys.exit(f"{root}/{st}/learned/stress.json: no reference scores (run it with --reference)")
        by = lambda d: {s["scenario"]: s for s in d["scores"]}
        ref, lrn, gen = by(learned["reference"]), by(learned), by(general)
        for s in learned["scores"]:
            if s["scenario"] not in units:
                order.append(s["scenario"])
                units[s["scenario"]] = s["unit"]
        columns.append((learned["speed"], ref, lrn, gen))
    print("| scenario | " + " | ".join(f"{c[0]:g} m/s" for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    for name in order:
        cells = [" / ".join(cell(d[name]) if name in d else "–" for d in c[1:]) for c in columns]
        print(f"| {name} ({units[name]}) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
