#!/bin/bash
# upload_status.sh BIN_DIR [MIB] [PORT]: how deaf the master is while a client uploads a big
# scene (docs/master-threads.md). A fresh master (BIN_DIR/slabfarm, equal slabs, no worker), a
# status poller over one connection (BIN_DIR/bench_status_client, a request every 2 ms), one
# `submit` of a scene with a MIB-MiB file (default 256): chunk writes, the last chunk's hash of
# the whole file, the submit's check. Prints the status round trips while the submit ran:
# p50 / p99 / max and how many took over 100 ms. Scratch in ${TMPDIR:-/tmp}/upload_status.
set -eu
BIN=$(cd "$1" && pwd); MIB=${2:-256}; PORT=${3:-47911}
D=${TMPDIR:-/tmp}/upload_status
rm -rf "$D/spool"; mkdir -p "$D/scene"
if [ "$(stat -c %s "$D/scene/tri.mtl" 2>/dev/null || echo 0)" -lt $((MIB << 20)) ]; then
  printf 'mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl white\nf 1 2 3\n' > "$D/scene/tri.obj"
  { printf 'newmtl white\nKd 1 1 1\n'; head -c $((MIB << 20)) /dev/zero | tr '\0' '#'; printf '\n'; } > "$D/scene/tri.mtl"
fi
printf 'scene = "%s/scene/tri.obj"\noutput = "%s/out.psd"\n[render]\nsize = "16x8"\nsubpixels = 1\nlayers = "default"\nthreads = 1\nslab_rows = 8\n' "$D" "$D" > "$D/job.toml"
"$BIN/slabfarm" master --bind tcp://127.0.0.1:$PORT --spool "$D/spool" --slab-rows 8 > "$D/master.log" 2>&1 &
MASTER=$!
trap 'kill $MASTER 2>/dev/null || true' EXIT
sleep 1
# Enough requests to outlast the submit (they are counted only while it runs).
"$BIN/bench_status_client" --master tcp://127.0.0.1:$PORT --count 40000 --pause-ms 2 > "$D/status.jsonl" 2>&1 &
POLLER=$!
sleep 0.5
T0=$(date +%s.%N)
"$BIN/slabfarm" submit --master tcp://127.0.0.1:$PORT --timeout 120 "$D/job.toml" > /dev/null
SUBMIT=$(echo "$(date +%s.%N) - $T0 + 0.5" | bc)
wait $POLLER
python3 - "$D/status.jsonl" "$SUBMIT" <<'PY'
import json, sys
window = float(sys.argv[2])
ms = sorted(json.loads(l)["ms"] for l in open(sys.argv[1]) if l.startswith("{") and json.loads(l)["t"] <= window)
n = len(ms)
print(f"submit {window - 0.5:.1f} s; status n {n}: p50 {ms[n // 2]:.2f} / p99 {ms[int(n * .99)]:.2f} / max {ms[-1]:.1f} ms; "
      f"{sum(m > 100 for m in ms)} over 100 ms")
PY
