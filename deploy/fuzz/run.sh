#!/usr/bin/env bash
# Builds and runs one libFuzzer target (clang-14, ASan + UBSan, every library instrumented):
#   deploy/fuzz/run.sh [target] [-runs=N] [other libFuzzer flags ...]
# targets: rtcm (default), rinex_obs, rinex_nav, toml, ntrip, dds. N defaults to 1000000.
# Build dir: build-fuzz/ (configured with -DLDRN_FUZZ=ON on first use). Corpus: build-fuzz/corpus/
# <target>/ (seeded from our encoders or the bundled data on first use, grown by libFuzzer).
# Crash/leak/timeout inputs land in build-fuzz/artifacts/<target>/. The last line:
#   fuzz: target=T runs=N seconds=S execs_per_s=R findings=K
# (findings = artifacts written by this run); exit status 0 only when K = 0.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
target=rtcm
if [[ $# -gt 0 && $1 != -* ]]; then target=$1; shift; fi
runs=1000000
extra=()
for a in "$@"; do
  case $a in
    -runs=*) runs=${a#-runs=} ;;
    *) extra+=("$a") ;;
  esac
done
case $target in
  rtcm) exe=fuzz_rtcm; max_len=2048 ;;
  rinex_obs) exe=fuzz_rinex_obs; max_len=8192 ;;
  rinex_nav) exe=fuzz_rinex_nav; max_len=8192 ;;
  toml) exe=fuzz_toml; max_len=4096 ;;
  ntrip) exe=fuzz_ntrip; max_len=4096 ;;
  dds) exe=fuzz_dds; max_len=8192 ;;
  *) echo "unknown target '$target' (rtcm, rinex_obs, rinex_nav, toml, ntrip, dds)" >&2; exit 2 ;;
esac
build=$root/build-fuzz
if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S "$root" -B "$build" -DLDRN_FUZZ=ON -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache >/dev/null
fi
seeders=()
[[ $target == rtcm ]] && seeders=(rtcm_fuzz_seeds)
[[ $target == dds ]] && seeders=(dds_fuzz_seeds)
cmake --build "$build" -j2 --target "$exe" "${seeders[@]}" >/dev/null
corpus=$build/corpus/$target
artifacts=$build/artifacts/$target
mkdir -p "$corpus" "$artifacts"
if [[ -z $(ls -A "$corpus") ]]; then
  case $target in
    rtcm) "$build/bin/rtcm_fuzz_seeds" "$corpus" tests/data/matrtklib_static/base.nav >/dev/null ;;
    dds) "$build/bin/dds_fuzz_seeds" "$corpus" tests/data/matrtklib_static/base.nav >/dev/null ;;
    rinex_obs) # the bundled observation files, cut to max_len (libFuzzer would truncate them)
      for f in tests/data/*/*.obs sim/tests/data/*.obs; do
        if [[ -f $f ]]; then head -c $max_len "$f" > "$corpus/$(echo "$f" | tr / _)"; fi
      done ;;
    rinex_nav)
      for f in tests/data/*/*.nav tests/data/*/*.rnx; do
        if [[ -f $f ]]; then head -c $max_len "$f" > "$corpus/$(echo "$f" | tr / _)"; fi
      done ;;
    ntrip) # requests of each kind (the caster's own tests hold more)
      printf 'GET / HTTP/1.0\r\n\r\n' > "$corpus/sourcetable"
      printf 'GET /BASE1 HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nAuthorization: Basic YTpi\r\n\r\n' > "$corpus/v2"
      printf 'SOURCE pw /NEW\r\nSource-Agent: NTRIP x\r\n\r\n' > "$corpus/source"
      printf 'POST /NEW HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nabcde\r\n0\r\n\r\n' > "$corpus/post"
      printf 'GET /NEAR HTTP/1.0\r\n\r\n$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n' > "$corpus/near" ;;
    toml)
      for f in deploy/configs/*.toml sim/scenarios/*.toml; do
        if [[ -f $f ]]; then head -c $max_len "$f" > "$corpus/$(echo "$f" | tr / _)"; fi
      done ;;
  esac
fi
before=$(ls "$artifacts" | wc -l)
log=$build/fuzz_$target.log
start=$(date +%s.%N)
set +e
(cd "$artifacts" && "$build/bin/$exe" -runs="$runs" -max_len=$max_len -artifact_prefix="$artifacts/" \
  -print_final_stats=1 "${extra[@]}" "$corpus") >"$log" 2>&1
status=$?
set -e
end=$(date +%s.%N)
done_line=$(grep -E '^Done [0-9]+ runs' "$log" | tail -1 || true)
executed=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' | tail -1)
executed=${executed:-0}
after=$(ls "$artifacts" | wc -l)
findings=$((after - before))
seconds=$(echo "$end - $start" | bc)
rate=$(echo "scale=0; $executed / $seconds" | bc)
tail -5 "$log" | sed 's/^/  /'
[[ -n $done_line ]] && echo "  $done_line"
if [[ $status -ne 0 ]]; then
  echo "  libFuzzer exit status $status: see $log and $artifacts" >&2
  [[ $findings -eq 0 ]] && findings=1
fi
echo "fuzz: target=$target runs=$executed seconds=${seconds%.*} execs_per_s=$rate findings=$findings"
[[ $findings -eq 0 ]]
