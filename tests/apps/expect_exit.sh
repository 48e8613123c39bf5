#!/usr/bin/env bash
# Runs a command and checks its exit code and, optionally, that stderr holds one
# line containing a given text and that a given output path does NOT exist.
# Usage: expect_exit.sh CODE 'TEXT|-' 'ABSENT_PATH|-' -- command args...
set -u
want=$1 text=$2 absent=$3; shift 4
err=$(mktemp)
"$@" >/dev/null 2>"$err"
rc=$?
status=0
if [ "$rc" != "$want" ]; then echo "exit code $rc, expected $want"; status=1; fi
if [ "$text" != "-" ]; then
  if ! grep -qF -- "$text" "$err"; then echo "stderr lacks '$text'"; status=1; fi
  n=$(grep -c . "$err"); if [ "$n" != 1 ]; then echo "stderr has $n lines, expected 1"; status=1; fi
fi
if [ "$absent" != "-" ] && compgen -G "$absent" >/dev/null; then echo "output left behind: $absent"; status=1; fi
echo "--- stderr:"; cat "$err"; rm -f "$err"
exit $status
