#!/usr/bin/env bash
# Batch throughput: `linedraw batch` over the ~100k-face shared models (dragon, armadillo,
# max-planck, horse, lucy) at 8 views each and 1440x900, once for PNG and once for SVG; prints
# drawings per second and per core (wall time of the whole run, loading and preparation
# included) and the rows' mean per-view timings (wall time of each view, with views running in
# parallel: not CPU time). The machine's load average is printed too: other work skews it.
#
#   scripts/bench-batch.sh [BIN]      # BIN defaults to target/release/linedraw
#
# Environment: LINEDRAW_MODELS (default ../shared/models), VIEWS (8), SIZE (1440x900),
# THREADS (default: every core). The goal of issue #11 is 20 PNG drawings/s per core.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/release/linedraw}")
models=${LINEDRAW_MODELS:-../shared/models}
views=${VIEWS:-8}
size=${SIZE:-1440x900}
cores=${THREADS:-$(nproc)}
inputs=()
for m in stanford-dragon armadillo max-planck horse lucy; do
    f=$models/$m.ply
    [ -f "$f" ] || { echo "missing $f (set LINEDRAW_MODELS)" >&2; exit 1; }
    inputs+=("$f")
done
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
echo "linedraw batch: ${#inputs[@]} models x $views views at $size on $cores threads (load average: $(cut -d' ' -f1-3 /proc/loadavg))"
for fmt in png svg; do
    start=$(date +%s.%N)
    "$bin" --threads "$cores" batch "${inputs[@]}" -o "$tmp/$fmt" --views "$views" \
        --size "$size" --format "$fmt" --force 2> "$tmp/$fmt.log" \
        || { cat "$tmp/$fmt.log" >&2; exit 1; }
    end=$(date +%s.%N)
    python3 - "$tmp/$fmt/index.jsonl" "$start" "$end" "$cores" "$fmt" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
start, end, cores, fmt = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
ok = [r for r in rows if r["status"] == "ok"]
wall = end - start
n = len(ok)
mean = lambda k: sum(r["timings"][k] for r in ok) / max(n, 1)
# Load and prepare once per model (the rows of a model share them).
prep = sum({r["name"]: r["timings"]["load_ms"] + r["timings"]["prepare_ms"] for r in ok}.values()) / 1e3
print(f"{fmt}: {n} drawings in {wall:.2f} s wall: {n / wall:.2f} drawings/s, {n / wall / cores:.2f} per core;"
      f" mean per view (wall, views in parallel) extract {mean('extract_ms'):.1f} ms, draw {mean('draw_ms'):.1f} ms,"
      f" write {mean('write_ms'):.1f} ms; load + prepare {prep:.2f} s for all models")
PY
done
