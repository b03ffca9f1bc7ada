#!/usr/bin/env bash
# Hostile input to the gaitlab command (issue 9, §5): each case ends within seconds with one line
# on stderr naming the culprit and a non-zero exit — never a crash, a hang or an exhausted memory.
# usage: bad_input_test.sh GAITLAB_BINARY SOURCE_DIR
set -u
G=$1
SRC=$2
HYQ=$SRC/data/robots/hyq/hyq.urdf
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
passed=0 failed=0
result() {  # PASS|FAIL NAME: prints and counts one check
  echo "$1 $2"
  if [ "$1" = PASS ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
}

# limited CMD...: runs CMD with at most 4 GB of memory. Under AddressSanitizer (scripts/sanitize.sh),
# which reserves terabytes of address space for its shadow, the cap is on the resident size instead.
if ldd "$G" 2>/dev/null | grep -q libasan; then
  limited() { ASAN_OPTIONS="${ASAN_OPTIONS:-}:hard_rss_limit_mb=4000" "$@"; }
else
  limited() { (ulimit -v 4000000; "$@"); }
fi

# expect_error NAME PATTERN CMD...: rc in [1, 127], one stderr line matching PATTERN, within 20 s
# and 4 GB of memory.
expect_error() {
  local name=$1 pat=$2
  shift 2
  limited timeout 20 "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -lt 124 ] && [ "$(wc -l <"$T/err")" -eq 1 ] && grep -q -- "$pat" "$T/err"; then
    result PASS "$name"
  else
    result FAIL "$name (rc=$rc: $(head -c 400 "$T/err"))"
  fi
}

expect_error "unknown subcommand" "unknown subcommand 'xyz'" "$G" xyz
expect_error "--urdf /dev/zero" "URDF file '/dev/zero'" "$G" info --urdf /dev/zero
expect_error "--config /dev/zero" "config file '/dev/zero'" "$G" contact rest --config /dev/zero
expect_error "--urdf directory" "directory" "$G" info --urdf "$T"

python3 - "$T" <<'PY'
import sys
t = sys.argv[1]
open(f"{t}/nested.urdf", "w").write('<robot name="t">\n' + "<a>" * 50000)
links = '<link name="l0"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>\n'
for i in range(1, 20001):
    links += (f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
              f'</inertial></link>\n<joint name="j{i}" type="continuous"><parent link="l{i-1}"/><child link="l{i}"/>'
              f'<axis xyz="0 1 0"/></joint>\n')
open(f"{t}/chain.urdf", "w").write('<robot name="chain">\n' + links + "</robot>\n")
PY
expect_error "50,000 nested elements" "nest deeper" "$G" info --urdf "$T/nested.urdf"
# A valid 20,000-link chain: loads (info prints it) well within the time limit.
if limited timeout 20 "$G" info --urdf "$T/chain.urdf" --json >"$T/chain.json" 2>"$T/err" &&
   python3 -c "import json; d=json.load(open('$T/chain.json')); assert len(d['joints'])==20000"; then
  result PASS "20,000-link chain loads"; else result FAIL "20,000-link chain loads ($(head -c 300 "$T/err"))"; fi

# The shipped HyQ, mutated one way each.
mutate() {  # NAME PYTHON-EXPRESSION-ON-s
  python3 -c "
import sys
s = open('$HYQ').read()
s = $2
open('$T/$1.urdf', 'wb').write(s.encode('utf-8', 'surrogateescape'))"
}
mutate longname "s.replace('<robot name=\"hyq\"', '<robot name=\"' + 'r' * (50 << 20) + '\"', 1)"
expect_error "50 MB robot name" "robot name" "$G" simulate --urdf "$T/longname.urdf" --duration 0.01
mutate notutf8 "s.replace('<robot name=\"hyq\"', '<robot name=\"hyq\\udcff\"', 1)"  # byte 0xff
expect_error "non-UTF-8 robot name --json" "UTF-8" "$G" info --urdf "$T/notutf8.urdf" --json
mutate heavy "s.replace('<mass value=\"2.93\"', '<mass value=\"1e308\"', 1)"
expect_error "mass 1e308" "hipassembly.*mass" "$G" simulate --urdf "$T/heavy.urdf" --duration 0.01
mutate tiny "s.replace('<mass value=\"2.93\"', '<mass value=\"3e-310\"', 1)"
expect_error "mass 3e-310" "hipassembly.*mass" "$G" simulate --urdf "$T/tiny.urdf" --duration 0.01
mutate twomass "s.replace('<mass value=\"2.93\"/>', '<mass value=\"2.93\"/><mass value=\"5\"/>', 1)"
expect_error "repeated <mass>" "hipassembly.*second <mass>" "$G" info --urdf "$T/twomass.urdf"
mutate doctype "s.replace('<robot', '<!DOCTYPE robot>\n<robot', 1)"
expect_error "DOCTYPE" "DOCTYPE" "$G" info --urdf "$T/doctype.urdf"

# A 480-byte YAML alias bomb (9 levels of 9 aliases).
python3 - "$T/bomb.yaml" <<'PY'
import sys
y = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]\n"
for i in range(1, 10):
    y += f"a{i}: &a{i} [" + ", ".join([f"*a{i-1}"] * 9) + "]\n"
open(sys.argv[1], "w").write(y)
PY
expect_error "YAML alias bomb" "bomb.yaml.*alias" "$G" contact rest --config "$T/bomb.yaml"
expect_error "--set beyond the double range" "sim.step" "$G" contact rest --set sim.step=1e999

echo "bad_input_test: $passed passed, $failed failed"
[ $failed -eq 0 ]
