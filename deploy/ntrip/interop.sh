#!/usr/bin/env bash
# RTKLIB as a real NTRIP client of ldrn_server's caster, end to end, on loopback.
#
#   deploy/ntrip/interop.sh [--out DIR] [-n STATIONS] [-s SPEED]
#
#  1. deploy/network/network.sh start -n N -s SPEED --ntrip-port P: N stations replaying the bundled
#     real base (tests/data/matrtklib_static, 180 s at 1 Hz), the server with its caster, the rover.
#  2. The sourcetable (v2, curl): every station mountpoint (STR) is listed.
#  3. Every mountpoint pulled with RTKLIB's str2str (NTRIP v1, its only client protocol) for the
#     whole run, and over v2 with curl --raw (chunked transfer kept, then de-chunked here).
#  4. RTKLIB's str2str relays the first mountpoint to an upload mountpoint NEW
#     (-out ntrips://, a v1 SOURCE upload): it must appear in the sourcetable and in the archive.
#  5. convbin turns each capture into RINEX; it must match (a) our own decoder on the same capture
#     (ldrn_ntrip decode) and (b) the station's input, which is what the archive holds, within
#     RTCM MSM7 resolution plus RINEX's printed digits (ldrn_ntrip compare) -> convbin_match.
#  6. rnx2rtkp on the rover file against the pulled base (convbin RINEX, ephemerides from the stream
#     too), scored by ldrn_eval against the static truth -> rnx2rtkp_P_V (percent); printed beside
#     rnx2rtkp on the original base files and our own network rover of the same run.
#  7. v2 check: HTTP/1.1 200 status line, Transfer-Encoding: chunked, a well-formed chunk sequence
#     whose payload is CRC-valid RTCM that decodes -> v2_chunked.
#  8. ldrn_station's own push (NTRIP server role, [[ntrip_push]], v2 POST): one more station replaying
#     the same base (on a DDS domain of its own, so the server knows it only through the caster)
#     pushes to the mountpoint PUSHED; str2str pulls PUSHED, convbin turns it into RINEX, which must
#     match the station's input within two MSM7 roundings plus RINEX's digits, and the archive must
#     hold PUSHED's epochs. Its line: "interop.sh: station_push=yes|no ...".
# Last line: interop: mountpoints=N pulled=N convbin_match=yes|no rnx2rtkp_P_V=X upload_archived=yes|no v2_chunked=yes|no
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
BIN="${LDRN_BIN:-$REPO/build/bin}"
OUT=""; N=2; SPEED=4
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2;;
    -n) N="$2"; shift 2;;
    -s) SPEED="$2"; shift 2;;
    *) echo "interop.sh: unknown option $1" >&2; exit 2;;
  esac
done
die() { echo "interop.sh: $*" >&2; exit 2; }
for b in ldrn_server ldrn_station ldrn_rover ldrn_eval ldrn_ntrip; do [[ -x "$BIN/$b" ]] || die "$BIN/$b not built"; done
for t in str2str convbin rnx2rtkp curl python3 sqlite3; do command -v "$t" >/dev/null || die "$t not installed (deploy/setup.sh)"; done
OUT="${OUT:-$(mktemp -d /tmp/ldrn_ntrip_interop.XXXXXX)}"
mkdir -p "$OUT"; OUT="$(cd "$OUT" && pwd)"
RUN="$OUT/net"
D="$REPO/tests/data/matrtklib_static"
REF="2024/06/24 08:20:00"   # near the data (MSM carries only the time of week)
PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
DOMAIN=$((100 + RANDOM % 100))
PIDS=()
cleanup() {
  local p
  for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  "$REPO/deploy/network/network.sh" stop -r "$RUN" >/dev/null 2>&1 || true
}
trap cleanup EXIT

"$REPO/deploy/network/network.sh" start -n "$N" -s "$SPEED" -d "$DOMAIN" -r "$RUN" --ntrip-port "$PORT" > "$OUT/network.log"
V2=(-H "Ntrip-Version: Ntrip/2.0" -H "User-Agent: NTRIP curl")
# 2. Sourcetable: wait for the N station mountpoints.
MOUNTS=()
for _ in $(seq 100); do
  curl -s "${V2[@]}" "http://127.0.0.1:$PORT/" -o "$OUT/sourcetable.txt" || true
  mapfile -t MOUNTS < <(grep '^STR;' "$OUT/sourcetable.txt" 2>/dev/null | cut -d';' -f2 | grep -v '^NEAR$' || true)
  [[ ${#MOUNTS[@]} -ge $N ]] && break
  sleep 0.1
done
[[ ${#MOUNTS[@]} -ge 1 ]] || die "no mountpoints in the sourcetable (see $RUN/server.log)"
echo "interop.sh: caster 127.0.0.1:$PORT, mountpoints: ${MOUNTS[*]}"
# 3. Pull every mountpoint: str2str (v1) and curl (v2, chunked kept).
for m in "${MOUNTS[@]}"; do
  str2str -in "ntrip://127.0.0.1:$PORT/$m" -out "file://$OUT/$m.rtcm" > "$OUT/str2str_$m.log" 2>&1 &
  PIDS+=($!)
  curl -s -N --raw "${V2[@]}" -D "$OUT/$m.v2.headers" -o "$OUT/$m.v2.raw" "http://127.0.0.1:$PORT/$m" &
  PIDS+=($!)
done
# NEAR: str2str sends its position as GGA every second (-p, -n); the caster picks the station.
read -r BLAT BLON BH < "$D/base_position.txt" || true  # no final newline
str2str -in "ntrip://127.0.0.1:$PORT/NEAR" -p "$BLAT" "$BLON" "$BH" -n 1000 -out "file://$OUT/NEAR.rtcm" > "$OUT/str2str_NEAR.log" 2>&1 &
PIDS+=($!)
# 4. RTKLIB relays the first mountpoint as a third-party station uploading to NEW (v1 SOURCE).
str2str -in "ntrip://127.0.0.1:$PORT/${MOUNTS[0]}" -out "ntrips://:upload@127.0.0.1:$PORT/NEW" > "$OUT/str2str_upload.log" 2>&1 &
PIDS+=($!)
# 8. ldrn_station pushing to PUSHED (v2 POST); str2str pulls it once it is in the sourcetable.
printf '[station]\nid = "pushst"\n[dds]\ndomain_id = %s\n[publish]\nlnav_predictions = false\n[[ntrip_push]]\nhost = "127.0.0.1"\nport = %s\nmountpoint = "PUSHED"\nversion = 2\n' \
  $((DOMAIN + 1)) "$PORT" > "$OUT/push_station.toml"
CYCLONEDDS_URI="file://$REPO/deploy/dds/loopback.xml" "$BIN/ldrn_station" --config "$OUT/push_station.toml" --rinex "$D/base.obs" \
  --nav "$D/base.nav" --speed "$SPEED" > "$OUT/push_station.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
  curl -s "${V2[@]}" "http://127.0.0.1:$PORT/" 2>/dev/null | grep -q '^STR;PUSHED;' && break
  sleep 0.1
done
str2str -in "ntrip://127.0.0.1:$PORT/PUSHED" -out "file://$OUT/PUSHED.rtcm" > "$OUT/str2str_PUSHED.log" 2>&1 &
PIDS+=($!)
# Wait for the network's rover to finish (the stations stop with the data).
rpid="$(cat "$RUN/rover.pid")"
while kill -0 "$rpid" 2>/dev/null; do sleep 0.5; done
curl -s "${V2[@]}" "http://127.0.0.1:$PORT/" -o "$OUT/sourcetable_end.txt" || true
curl -s "http://127.0.0.1:$(cat "$RUN/http_port")/api/status" -o "$OUT/status.json" || true
sleep 1
for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null || true; done
sleep 1
"$REPO/deploy/network/network.sh" stop -r "$RUN" >/dev/null
PIDS=()

# 5. convbin vs our decoder vs the station's input.
pulled=0; match=yes
for m in "${MOUNTS[@]}"; do
  f="$OUT/$m.rtcm"
  if [[ ! -s "$f" ]]; then echo "interop.sh: $m: nothing pulled"; match=no; continue; fi
  convbin -r rtcm3 -tr "$REF" -v 3.04 -od -os -o "$OUT/${m}_convbin.obs" -n "$OUT/${m}_convbin.nav" "$f" > "$OUT/convbin_$m.log" 2>&1 || true
  if ! "$BIN/ldrn_ntrip" decode "$f" --ref "$REF" --out "$OUT/${m}_ldrn.obs" > "$OUT/decode_$m.log" 2>&1; then
    echo "interop.sh: $m: our decoder refused the capture: $(tail -1 "$OUT/decode_$m.log")"; match=no; continue
  fi
  [[ -s "$OUT/${m}_convbin.obs" ]] || { echo "interop.sh: $m: convbin wrote nothing"; match=no; continue; }
  pulled=$((pulled + 1))
  # convbin prints 3 decimals (m, cycles) and keeps C/N0 at 0.25 dB-Hz; MSM7: 0.3 mm code, 0.07 mm phase.
  if ! "$BIN/ldrn_ntrip" compare "$OUT/${m}_convbin.obs" "$OUT/${m}_ldrn.obs" --code-tol-m 0.0011 --phase-tol-cyc 0.0011 \
        --cn0-tol-dbhz 0.26 --min-values 1000 > "$OUT/compare_${m}_ours.txt"; then match=no; fi
  if ! "$BIN/ldrn_ntrip" compare "$OUT/${m}_convbin.obs" "$D/base.obs" --code-tol-m 0.0014 --phase-tol-cyc 0.0015 \
        --cn0-tol-dbhz 0.26 --min-values 1000 > "$OUT/compare_${m}_input.txt"; then match=no; fi
  echo "interop.sh: $m: convbin vs ldrn decode:  $(cat "$OUT/compare_${m}_ours.txt")"
  echo "interop.sh: $m: convbin vs station input: $(cat "$OUT/compare_${m}_input.txt")"
done
[[ $pulled -eq ${#MOUNTS[@]} ]] || match=no

# 6. rnx2rtkp on the rover against the pulled base (and, for reference, against the original files).
read -r TLAT TLON TH < "$D/rover_position.txt" || true
cat > "$OUT/rtklib.conf" <<CONF
pos1-posmode       =kinematic
pos1-frequency     =l1+2
pos1-soltype       =forward
pos1-elmask        =15
pos1-dynamics      =off
pos1-ionoopt       =brdc
pos1-tropopt       =saas
pos1-sateph        =brdc
pos1-navsys        =11
pos2-armode        =continuous
pos2-arthres       =3
pos2-maxage        =30
out-solformat      =llh
out-outhead        =on
out-timesys        =gpst
out-height         =ellipsoidal
ant2-postype       =rinexhead
CONF
pv() {  # P_V (percent) of a solution file against the static truth
  "$BIN/ldrn_eval" --truth-llh "$TLAT,$TLON,$TH" --schedule "$D/rover.obs" --solution "$1" --label x --json "$1.json" > "$1.eval.txt" 2>&1 || true
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))[0]; v=r["P_V"]; print("n/a" if v is None else f"{100*v:.1f}" if v <= 1 else f"{v:.1f}")' "$1.json" 2>/dev/null || echo n/a
}
M0="${MOUNTS[0]}"
PV=n/a
if [[ -s "$OUT/${M0}_convbin.obs" ]]; then
  NAVF="$OUT/${M0}_convbin.nav"; [[ -s "$NAVF" ]] || NAVF="$D/base.nav"
  rnx2rtkp -k "$OUT/rtklib.conf" -o "$OUT/rnx2rtkp_pulled.pos" "$D/rover.obs" "$OUT/${M0}_convbin.obs" "$NAVF" > /dev/null 2>&1 || true
  PV="$(pv "$OUT/rnx2rtkp_pulled.pos")"
fi
rnx2rtkp -k "$OUT/rtklib.conf" -o "$OUT/rnx2rtkp_files.pos" "$D/rover.obs" "$D/base.obs" "$D/base.nav" > /dev/null 2>&1 || true
PV_FILES="$(pv "$OUT/rnx2rtkp_files.pos")"
PV_ROVER=n/a; [[ -s "$RUN/rover.pos" ]] && PV_ROVER="$(pv "$RUN/rover.pos")"
echo "interop.sh: P_V rnx2rtkp on the pulled base $PV %, rnx2rtkp on the original files $PV_FILES %, ldrn rover over DDS (same run) $PV_ROVER %"

if "$BIN/ldrn_ntrip" decode "$OUT/NEAR.rtcm" --ref "$REF" --out "$OUT/NEAR_ldrn.obs" > "$OUT/decode_NEAR.log" 2>&1; then
  echo "interop.sh: NEAR (str2str sending GGA): $(cat "$OUT/decode_NEAR.log")"
else
  echo "interop.sh: NEAR (str2str sending GGA): nothing decodable received ($(tail -1 "$OUT/decode_NEAR.log"))"
fi

# 4 (check). The upload: listed in the sourcetable and archived.
up=no
n_up="$(sqlite3 "$RUN/archive.sqlite" "SELECT COUNT(*) FROM epochs WHERE station='NEW';" 2>/dev/null || echo 0)"
if grep -q '^STR;NEW;' "$OUT/sourcetable_end.txt" 2>/dev/null && [[ "${n_up:-0}" -gt 0 ]]; then up=yes; fi
echo "interop.sh: upload NEW: $n_up epochs archived; sourcetable: $(grep '^STR;NEW;' "$OUT/sourcetable_end.txt" 2>/dev/null | head -1)"

# 7. v2: status line, chunked header, well-formed chunks carrying valid RTCM.
v2=yes
for m in "${MOUNTS[@]}"; do
  h="$OUT/$m.v2.headers"
  if ! head -1 "$h" 2>/dev/null | grep -q '^HTTP/1.1 200 OK' || ! grep -qi '^Transfer-Encoding: chunked' "$h"; then
    echo "interop.sh: $m: v2 response headers not HTTP/1.1 200 chunked"; v2=no; continue
  fi
  if ! python3 - "$OUT/$m.v2.raw" "$OUT/$m.v2.rtcm" <<'PY'
import sys
raw = open(sys.argv[1], "rb").read(); out = bytearray(); i = 0; n = 0
while i < len(raw):
    j = raw.find(b"\r\n", i)
    if j < 0: break                      # the capture was cut mid-chunk when curl was stopped
    size = int(raw[i:j].split(b";")[0], 16)
    if size == 0: break
    if j + 2 + size + 2 > len(raw): break
    if raw[j + 2 + size:j + 4 + size] != b"\r\n": sys.exit("chunk %d not followed by CRLF" % n)
    out += raw[j + 2:j + 2 + size]; i = j + 4 + size; n += 1
if n == 0: sys.exit("no chunks")
open(sys.argv[2], "wb").write(out)
print("chunks", n, "bytes", len(out))
PY
  then echo "interop.sh: $m: v2 body is not a chunk sequence"; v2=no; continue; fi
  if ! "$BIN/ldrn_ntrip" decode "$OUT/$m.v2.rtcm" --ref "$REF" --out "$OUT/${m}_v2.obs" > "$OUT/decode_v2_$m.log" 2>&1; then
    echo "interop.sh: $m: v2 payload does not decode"; v2=no
  fi
done

# 8 (check). The station's push, pulled by str2str, through convbin, against the station's input.
push=no; n_push="$(sqlite3 "$RUN/archive.sqlite" "SELECT COUNT(*) FROM epochs WHERE station='PUSHED';" 2>/dev/null || echo 0)"
push_cmp="nothing pulled"
if [[ -s "$OUT/PUSHED.rtcm" ]]; then
  convbin -r rtcm3 -tr "$REF" -v 3.04 -od -os -o "$OUT/PUSHED_convbin.obs" -n "$OUT/PUSHED_convbin.nav" "$OUT/PUSHED.rtcm" > "$OUT/convbin_PUSHED.log" 2>&1 || true
  # Two MSM7 roundings (station -> caster, caster -> client): code 2 x 0.28 mm, phase 2 x 0.07 mm, + RINEX's digits.
  if [[ -s "$OUT/PUSHED_convbin.obs" ]] && "$BIN/ldrn_ntrip" compare "$OUT/PUSHED_convbin.obs" "$D/base.obs" --code-tol-m 0.0017 \
       --phase-tol-cyc 0.0016 --cn0-tol-dbhz 0.26 --min-values 1000 > "$OUT/compare_PUSHED_input.txt"; then
    [[ "${n_push:-0}" -gt 0 ]] && push=yes
  fi
  push_cmp="$(cat "$OUT/compare_PUSHED_input.txt" 2>/dev/null || echo "convbin wrote nothing")"
fi
echo "interop.sh: station_push=$push archived_epochs=${n_push:-0} convbin vs station input: $push_cmp; $(grep 'ntrip push' "$OUT/push_station.log" | tail -1)"

echo "interop: mountpoints=${#MOUNTS[@]} pulled=$pulled convbin_match=$match rnx2rtkp_P_V=$PV upload_archived=$up v2_chunked=$v2"
