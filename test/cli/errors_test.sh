#!/usr/bin/env bash
# Bad robot files and parameters, whatever the subcommand: one line on stderr naming the culprit
# and a non-zero exit, never a crash.
# usage: errors_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

expect_error "missing urdf" "nope.urdf" "$G" info --urdf "$T/nope.urdf"
echo '<robot name="x"><link name="a"></robot>' >"$T/broken.urdf"
expect_error "malformed urdf" "broken.urdf" "$G" info --urdf "$T/broken.urdf"
sed 's/<mass value="2.93"/<mass value="-2.93"/' "$REF/hyq/hyq.urdf" >"$T/negmass.urdf"
expect_error "negative mass" "hipassembly" "$G" info --urdf "$T/negmass.urdf"
expect_error "unknown foot link" "no_such_foot" "$G" info --foot-links no_such_foot
expect_error "unknown parameter" "contact.stifness" "$G" contact rest --set contact.stifness=1
expect_error "non-physical parameter" "contact.stiffness" "$G" contact rest --set contact.stiffness=-5
expect_error "NaN parameter" "contact.dissipation" "$G" contact rest --set contact.dissipation=nan
expect_error "unknown joint" "lf_knee" "$G" dynamics --joint lf_knee=0,0,0
finish
