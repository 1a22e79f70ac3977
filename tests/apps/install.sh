#!/usr/bin/env bash
# install.sh BUILD_DIR OUTDIR: `cmake --install` lays out bin/, lib/, include/, share/ and the package
# config; the installed tree still finds its cases after being moved (the data directory is relative
# to the programs); a project outside the workbench builds on the installed libraries with
# find_package(GranularWorkbench) and runs.
set -u
build=$1 out=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
unset GW_DATA_DIR
cmake --install "$build" --prefix "$out/prefix" >"$out/install.log" 2>&1 || { tail "$out/install.log"; fail "cmake --install"; }
for f in bin/compare bin/simulate bin/solve bin/scaling bin/lfo lib/libgw_compare.a lib/libgw_particles.a \
         lib/libgw_studies.a include/gw/compare/pipeline.hpp include/gw/particles/simulation.hpp \
         include/gw/runs/run.hpp include/gw/studies/plan.hpp \
         share/granular-workbench/cases/leidenfrost.toml share/granular-workbench/reference \
         lib/cmake/GranularWorkbench/GranularWorkbenchConfig.cmake \
         lib/cmake/GranularWorkbench/GranularWorkbenchConfigVersion.cmake; do
  [ -e "$out/prefix/$f" ] || fail "the installed tree lacks $f"
done
# Relocatable: move the tree; its programs find their cases in the new place.
mv "$out/prefix" "$out/moved"
msg=$("$out/moved/bin/solve" --case no-such-case --output "$out/solve" 2>&1) && fail "an unknown case was accepted"
echo "$msg" | grep -q "$out/moved/share/granular-workbench/cases/no-such-case.toml" ||
  fail "the moved programs do not look for cases in the moved tree: $msg"
"$out/moved/bin/solve" --case leidenfrost --output "$out/solve" >"$out/solve.log" 2>&1 ||
  { tail "$out/solve.log"; fail "the installed solve did not run the shipped case"; }
# Another project builds on the installed libraries.
cmake -S "$here/consumer" -B "$out/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$out/moved" >"$out/consumer-configure.log" 2>&1 ||
  { tail -20 "$out/consumer-configure.log"; fail "find_package(GranularWorkbench) failed"; }
cmake --build "$out/consumer" >"$out/consumer-build.log" 2>&1 || { tail -20 "$out/consumer-build.log"; fail "the consumer does not build"; }
result=$("$out/consumer/consumer" "$out/moved/share/granular-workbench/cases/leidenfrost.toml") ||
  fail "the consumer failed: $result"
# The case's temperature-jump wall: the gas at the wall is colder than T0 = 30 (docs/agreement.md).
echo "$result" | grep -Eq "^leidenfrost: wall density [0-9.e+-]+, wall temperature 23\.6367$" ||
  fail "unexpected output: $result"
echo "install: laid out, relocatable, usable with find_package ($result)"
