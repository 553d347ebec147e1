#!/usr/bin/env bash
# Tries gnss-sdr 0.0.17 on other simulated signals (60 s open sky, same scene as run_acceptance.sh):
#   deploy/gnss-sdr/run_signal_try.sh <path/to/ldrn_ifgen> e1|l2c [work_dir]
# e1:  Galileo E1 B+C (galileo_e1_ishort.conf, pilot tracking, ~40 s of gnss-sdr on one core)
# l2c: GPS L2C CM (gps_l2c_cm_ishort.conf; gnss-sdr's L2 tracking runs ~7x slower than real time)
# Passes (exit 0) when every simulated satellite is tracked and at least one navigation message
# (I/NAV ephemeris / CNAV) is decoded; prints what was tracked and decoded. 77 = skipped.
set -euo pipefail
IFGEN=${1:?usage: run_signal_try.sh <ldrn_ifgen> e1|l2c [work_dir]}
WHAT=${2:?e1 or l2c}
HERE=$(cd "$(dirname "$0")" && pwd)
SHARED=${LDRN_SHARED_DATA:-$HERE/../../../shared/data}
NAV=$HERE/../../sim/data/SEPT1890.23P  # bundled
command -v gnss-sdr >/dev/null || { echo "SKIP: gnss-sdr not installed"; exit 77; }
[ -f "$NAV" ] || { echo "SKIP: $NAV absent"; exit 77; }
WORK=${3:-$(mktemp -d "${TMPDIR:-/tmp}/ldrn_gnss_sdr_$WHAT.XXXXXX")}
mkdir -p "$WORK"
COMMON=(--nav "$NAV" --llh 35.68,139.77,40 --start-week 2269 --start-tow 534600 --rate 4e6 --format ci16
        --cn0-zenith 49 --cn0-horizon 41)
case $WHAT in
  e1)  ARGS=(--systems E --band L1 --bandwidth 3.8e6); CONF=galileo_e1_ishort.conf; SYS=E ;;
  l2c) ARGS=(--band L2 --bandwidth 2.5e6); CONF=gps_l2c_cm_ishort.conf; SYS=G ;;
  *) echo "unknown signal $WHAT"; exit 2 ;;
esac
taskset -c 0 "$IFGEN" "${COMMON[@]}" "${ARGS[@]}" --duration 60 --out "$WORK/sky" | head -1
"$IFGEN" "${COMMON[@]}" "${ARGS[@]}" --truth-at 534630 | awk '{print $2}' | sort -u > "$WORK/expected.txt"
sed -e "s|@FILE@|$WORK/sky.sigmf-data|; s|@FS@|4000000|g; s|@OUT@|$WORK|" "$HERE/$CONF" > "$WORK/run.conf"
(cd "$WORK" && taskset -c 0 gnss-sdr --config_file="$WORK/run.conf" --log_dir="$WORK" > "$WORK/gnss-sdr.log" 2>&1) || true
sed 's/\x1b\[[0-9;]*m//g' "$WORK/gnss-sdr.log" > "$WORK/clean.log"
tracked=$(grep -oE "for satellite (Galileo|GPS) PRN E?[0-9]+" "$WORK/clean.log" | awk '{print $NF}' | sed -E 's/^E//' |
          awk -v s=$SYS '{printf "%s%02d\n", s, $1}' | sort -u)
decoded=$(grep -E "I/NAV message received|CNAV message received" "$WORK/clean.log" | sed -E 's/.*received in channel [0-9]+: //' | sort | uniq -c || true)
echo "expected: $(tr '\n' ' ' < "$WORK/expected.txt")"
echo "tracked:  $(echo $tracked)"
echo "decoded messages:"; echo "$decoded"
rc=0
for s in $(cat "$WORK/expected.txt"); do echo "$tracked" | grep -qx "$s" || { echo "FAIL: $s not tracked"; rc=1; }; done
[ -n "$decoded" ] || { echo "FAIL: no navigation message decoded"; rc=1; }
[ $rc -eq 0 ] && echo PASS || echo FAIL
rm -f "$WORK/sky.sigmf-data"
exit $rc
