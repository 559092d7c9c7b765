#!/usr/bin/env bash
# expect.sh <exit-code> <regex> <command...>: runs the command, requires that exit
# code and that its combined output matches the regex.
set -u
want_code="$1"; shift
want_re="$1"; shift
out="$("$@" 2>&1)"
code=$?
echo "$out"
if [ "$code" -ne "$want_code" ]; then echo "expect.sh: exit code $code, wanted $want_code"; exit 1; fi
if ! grep -Eq -- "$want_re" <<<"$out"; then echo "expect.sh: output does not match /$want_re/"; exit 1; fi
exit 0
