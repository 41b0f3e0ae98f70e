#!/usr/bin/env bash
# Runs one command and checks both its exit status and its output (stdout and stderr together).
#
# Why: ctest ignores the exit status of a test that sets PASS_REGULAR_EXPRESSION, so a command
# that printed the right text and then failed (or crashed after printing) would pass. Every CLI
# test goes through this script instead (tests/CMakeLists.txt: silo_cli_test).
#
# usage: check_cli.sh [--rc N|nonzero] [--regex ERE]... [--absent ERE]... [--after CMD]...
#                     -- command [args...]
#   --rc N        the exit status the command must return (default 0); "nonzero": any of 1-255
#   --regex ERE   must match the output; newlines are turned into spaces first, so ".*" spans
#                 lines as it does in ctest's PASS_REGULAR_EXPRESSION (grep -E syntax)
#   --absent ERE  must not match the output (same flattening)
#   --after CMD   a shell command run after the command, which must succeed (e.g. that no
#                 folder was written)
set -u
want_rc=0
regexes=()
absents=()
afters=()
while [ $# -gt 0 ]; do
  case "$1" in
    --rc) want_rc="$2"; shift 2 ;;
    --regex) regexes+=("$2"); shift 2 ;;
    --absent) absents+=("$2"); shift 2 ;;
    --after) afters+=("$2"); shift 2 ;;
    --) shift; break ;;
    *) echo "check_cli.sh: unknown option '$1'" >&2; exit 64 ;;
  esac
done
if [ $# -eq 0 ]; then
  echo "check_cli.sh: no command after --" >&2
  exit 64
fi

output=$("$@" 2>&1)
rc=$?
printf '%s\n' "$output"
flat=$(printf '%s' "$output" | tr '\n' ' ')

failed=0
if [ "$want_rc" = nonzero ]; then
  if [ "$rc" -eq 0 ]; then
    echo "check_cli.sh: FAIL: exit status 0, expected non-zero" >&2
    failed=1
  fi
elif [ "$rc" -ne "$want_rc" ]; then
  echo "check_cli.sh: FAIL: exit status $rc, expected $want_rc" >&2
  failed=1
fi
for re in "${regexes[@]+"${regexes[@]}"}"; do
  if ! printf '%s' "$flat" | grep -Eq -e "$re"; then
    echo "check_cli.sh: FAIL: output does not match: $re" >&2
    failed=1
  fi
done
for re in "${absents[@]+"${absents[@]}"}"; do
  if printf '%s' "$flat" | grep -Eq -e "$re"; then
    echo "check_cli.sh: FAIL: output matches what must be absent: $re" >&2
    failed=1
  fi
done
for cmd in "${afters[@]+"${afters[@]}"}"; do
  if ! sh -c "$cmd"; then
    echo "check_cli.sh: FAIL: after-check failed: $cmd" >&2
    failed=1
  fi
done
exit "$failed"
