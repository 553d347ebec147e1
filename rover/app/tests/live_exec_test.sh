#!/usr/bin/env bash
# ctest rover_live_exec: `ldrn_rover live` is the ldrn_rover_live binary beside ldrn_rover
# (rover/app/main.cpp), and ldrn_rover itself needs none of the network rover's libraries, so a
# post-processing run does not pay for loading them. Usage: live_exec_test.sh LDRN_ROVER_BIN
set -uo pipefail
BIN=$1
fail=0
# 1. Not linked: Cyclone DDS, Highway, FFTW (and what they bring: iceoryx, OpenSSL).
needed=$(readelf -d "$BIN" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
[ -n "$needed" ] || { echo "FAIL: readelf lists no NEEDED library of $BIN"; exit 1; }
echo "ldrn_rover needs: $(echo $needed)"
for lib in libddsc libhwy libfftw3 libiceoryx libssl libcrypto; do
  if grep -q "^$lib" <<<"$needed"; then echo "FAIL: ldrn_rover links $lib"; fail=1; fi
done
# 2. `ldrn_rover live --help` is ldrn_rover_live's help (its options), exit 0.
help=$("$BIN" live --help 2>&1); rc=$?
[ $rc -eq 0 ] || { echo "FAIL: ldrn_rover live --help exit $rc: $help"; fail=1; }
for opt in --station --nearest --sync-wall --rinex-out; do
  grep -q -- "$opt" <<<"$help" || { echo "FAIL: ldrn_rover live --help lacks $opt"; fail=1; }
done
# 3. Its argument errors come back as the live binary's (same exit status as ldrn_rover_live).
"$BIN" live --rinex /nonexistent.obs --out /tmp/x.pos > /dev/null 2>&1; rc1=$?
"$(dirname "$BIN")/ldrn_rover_live" --rinex /nonexistent.obs --out /tmp/x.pos > /dev/null 2>&1; rc2=$?
[ $rc1 -ne 0 ] && [ $rc1 -eq $rc2 ] || { echo "FAIL: exit status $rc1 through ldrn_rover live, $rc2 direct"; fail=1; }
# 4. Without ldrn_rover_live beside it: a clear error naming the missing binary, exit 127.
T=$(mktemp -d /tmp/ldrn_live_exec.XXXXXX); trap 'rm -rf "$T"' EXIT
cp "$BIN" "$T/ldrn_rover"
msg=$("$T/ldrn_rover" live --help 2>&1); rc=$?
[ $rc -eq 127 ] && grep -q "$T/ldrn_rover_live" <<<"$msg" || { echo "FAIL: without ldrn_rover_live: exit $rc, '$msg'"; fail=1; }
# 5. `ldrn_rover --help` still lists live.
"$BIN" --help | grep -qE '^ +live( |$)' || { echo "FAIL: ldrn_rover --help does not list live"; fail=1; }
[ $fail -eq 0 ] && echo "PASS"
exit $fail
