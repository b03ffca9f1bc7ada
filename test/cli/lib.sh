# Shared helpers of the CLI tests (test/cli/*_test.sh), sourced after setting G (the gaitlab
# binary) and SRC (the source tree): a scratch folder $T removed on exit, PASS/FAIL counting,
# JSON key checks, the one-line-error check, and tiny inline robots with closed-form answers.
set -u
REF=$SRC/data/robots
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }

# check NAME CMD...: PASS if CMD succeeds.
check() {
  local name=$1
  shift
  if "$@"; then ok "$name"; else bad "$name"; fi
}

json_has() {  # file key...: every key is at the top level of the JSON file
  python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
missing = [k for k in sys.argv[2:] if k not in d]
if missing: print("missing keys:", missing)
sys.exit(1 if missing else 0)
PY
}

# Bad input: one line on stderr naming the culprit, a non-zero exit, no crash (signal).
expect_error() {  # name pattern cmd...
  local name=$1 pat=$2
  shift 2
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -lt 128 ] && [ "$(wc -l <"$T/err")" -eq 1 ] && grep -q -- "$pat" "$T/err"; then
    ok "$name"
  else
    bad "$name (rc=$rc: $(cat "$T/err"))"
  fi
}

# A 10 kg sled: one box link with four 2 cm spheres at (+-0.15, +-0.10, 0). -> $T/sled.urdf
# A 2 kg ball: one link, one 5 cm sphere at its centre. -> $T/ball.urdf
write_test_robots() {
  python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
def link(name, m, inertia, spheres):
    col = "".join('<collision><origin xyz="%r %r %r"/><geometry><sphere radius="%r"/></geometry></collision>'
                  % (x, y, z, r) for x, y, z, r in spheres)
    return ('<robot name="%s"><link name="%s"><inertial><origin xyz="0 0 0"/><mass value="%r"/>'
            '<inertia ixx="%r" iyy="%r" izz="%r" ixy="0" ixz="0" iyz="0"/></inertial>%s</link></robot>'
            % (name, name, m, inertia, inertia, inertia, col))
open(T + "/sled.urdf", "w").write(link("sled", 10.0, 10.0 * (0.15**2 + 0.10**2) / 3,
                                        [(sx * 0.15, sy * 0.10, 0.0, 0.02) for sx in (-1, 1) for sy in (-1, 1)]))
open(T + "/ball.urdf", "w").write(link("ball", 2.0, 0.4 * 2.0 * 0.05**2, [(0.0, 0.0, 0.0, 0.05)]))
PY
}

# Five synthetic policies, smooth in speed, at 0.3, 0.6, ..., 1.5 m/s: DIR/<FORMAT % v>/policy.json
# (FORMAT a printf pattern, e.g. "v%.1f" or "speed_%.2f" as learn/table name their folders).
write_synthetic_policies() {  # dir format
  python3 - "$1" "$2" <<'PY'
import json, math, os, sys
for v in [0.3, 0.6, 0.9, 1.2, 1.5]:
    d, f = 0.6 - 0.1 * v, 1.5 + 0.3 * v
    p = {"speed": v, "meta": {"by": "cli_test"},
         "wcpg": {"H": 0.10 + 0.02 * math.sin(v), "L": v * d / f, "d": d, "f": f, "V": v, "substeps": 5},
         "gains": {"kp_kfe": [300 - 80 * v + 60 * v * math.sin(math.pi * i / 4) for i in range(8)],
                   "kd_kfe": [6 + v] * 8, "kp_roll": 2000 + 200 * v}}
    os.makedirs(os.path.join(sys.argv[1], sys.argv[2] % v))
    json.dump(p, open(os.path.join(sys.argv[1], sys.argv[2] % v, "policy.json"), "w"))
PY
}

# Ends the script: prints the counts, exits non-zero if any check failed.
finish() {
  echo "$pass passed, $fail failed"
  [ $fail -eq 0 ]
  exit $?
}
