#!/usr/bin/env python3
"""same_results.py [--ignore KEY]... A B FILE...: exit 0 if FILE is the same under folders A and B once the
wall-clock figures are taken out (they are the only thing a run may change from one try to the
next): JSON keys wall_time, rollouts_per_second, rtf, session_wall_time, learning_wall_time, and the
wall_time column of a CSV; and the folder's own path, written into files that name their siblings,
stands for itself; --ignore adds a JSON key to leave out (resumed_from after a resume). Everything else must match exactly: numbers as written, to the digit."""
import csv
import json
import sys

CLOCK = {"wall_time", "rollouts_per_second", "rtf", "session_wall_time", "learning_wall_time"}


def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in CLOCK}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x


def load(root, name):
    path = root + "/" + name
    if not path.endswith((".json", ".csv")):
        return open(path, "rb").read()
    text = open(path).read().replace(root, "<OUT>")
    if path.endswith(".json"):
        # parse_float=str: compare the digits written, not what Python rounds them to
        return strip(json.loads(text, parse_float=str, parse_constant=str))
    if path.endswith(".csv"):
        rows = list(csv.reader(text.splitlines()))
        keep = [i for i, h in enumerate(rows[0]) if h not in CLOCK]
        return [[r[i] for i in keep if i < len(r)] for r in rows]


def first_difference(a, b, where=""):
    if type(a) is not type(b):
        return where or "/"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return where + "/" + k
            d = first_difference(a[k], b[k], where + "/" + k)
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return where + " (length %d vs %d)" % (len(a), len(b))
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, "%s[%d]" % (where, i))
            if d:
                return d
        return None
    return None if a == b else "%s (%r vs %r)" % (where or "/", a, b)


def main():
    args = sys.argv[1:]
    while args and args[0] == "--ignore":
        CLOCK.add(args[1])
        args = args[2:]
    a, b, files = args[0], args[1], args[2:]
    bad = 0
    for f in files:
        d = first_difference(load(a, f), load(b, f))
        if d:
            print("%s differs between %s and %s at %s" % (f, a, b, d))
            bad += 1
    sys.exit(1 if bad else 0)


main()
