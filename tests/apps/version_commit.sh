#!/usr/bin/env bash
# version_commit.sh EXE SOURCE_DIR: the commit EXE --version reports is the source tree's HEAD now
# (taken at build time, so a commit after configuring is picked up by the next build), or
# "unknown" outside a git work tree.
set -u
exe=$1 src=$2
out=$("$exe" --version) || { echo "FAIL: $exe --version failed"; exit 1; }
echo "$out"
if head=$(git -C "$src" rev-parse HEAD 2>/dev/null); then
  expected="($head"
else
  expected="(unknown"
fi
case "$out" in
  *"$expected)"* | *"$expected-dirty)"*) exit 0 ;;
esac
echo "FAIL: expected the commit $expected) in the version line"
exit 1
