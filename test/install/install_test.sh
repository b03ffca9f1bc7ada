#!/usr/bin/env bash
# cmake --install of the build into a scratch prefix, then a consumer project built against it
# with find_package(gaitlab): its programs run (a plant from the installed robots, the installed
# runtime equal to the installed speed model, a controller loop on the runtime alone), and the
# installed CLI finds the installed robots.
# usage: install_test.sh BUILD_DIR SOURCE_DIR
set -eu
B=$1 SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$B" --prefix "$T/prefix" >"$T/install.log"
for f in include/gaitlab/plant/plant.h include/gaitlab/learn/runtime/gait_runtime.h lib/cmake/gaitlab/gaitlabConfig.cmake \
         lib/cmake/gaitlab/gaitlabTargets.cmake bin/gaitlab share/gaitlab/robots/hyq/hyq.urdf share/gaitlab/plots; do
  [ -e "$T/prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
cmake -S "$SRC/test/install/consumer" -B "$T/build" -DCMAKE_PREFIX_PATH="$T/prefix" >"$T/configure.log" 2>&1 ||
  { cat "$T/configure.log"; exit 1; }
cmake --build "$T/build" -j2 >"$T/build.log" 2>&1 || { tail -40 "$T/build.log"; exit 1; }
out=$("$T/build/consumer")
echo "consumer: $out"
"$T/build/controller"
# The installed CLI reads the installed robots (not the source tree): the same mass.
mv "$T/prefix" "$T/moved"  # and the prefix is relocatable
(cd / && "$T/moved/bin/gaitlab" info --robot hyq --json) >"$T/info.json"
python3 - "$T/info.json" "$out" "$T/moved" <<'PY'
import json, sys
info, out = json.load(open(sys.argv[1])), json.loads(sys.argv[2])
assert abs(info['mass'] - out['mass']) < 1e-9, (info['mass'], out['mass'])
assert info['source'].startswith(sys.argv[3] + '/share/gaitlab/robots/'), info['source']
assert out['ok'] and out['runtime_vs_model'] < 1e-12, out
print('installed CLI reads', info['source'])
PY
echo "PASS install + consumer"
