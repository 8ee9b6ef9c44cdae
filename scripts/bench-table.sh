#!/usr/bin/env bash
# Issue #13's table: load + prepare and per-frame times of one or more linedraw binaries on
# one or more models, from repeated `linedraw bench --threads 2` runs taken in turn (binary by
# binary within each round, so that a slow spell of the machine hits every binary alike).
#
#   scripts/bench-table.sh [-n RUNS] [--frames F] [--cold] [--bin PATH]... MODEL...
#
# Prints, per binary and model: the fastest and the median load + prepare (ms), the prepare
# stages of the fastest run, and the fastest and median per-frame time (fields + extraction,
# the median over F views of each run). RUNS defaults to 5, F to 200, the binary to
# target/release/linedraw.
#
# --cold sleeps 5 s before each run. This project's machines are Firecracker virtual machines
# with free page reporting: memory a process frees goes back to the host within about 2 s, and
# a page the host has taken back costs a fault in the host when it is next touched (1-3 ms a
# megabyte from one thread, about 1 ms from two). Runs in quick succession reuse the pages the
# last one freed (warm); a run after an idle spell pays for every page it touches (cold: on the
# 4.4M-face bunny about +0.4 s of load + prepare). Without --cold the runs follow each other, and
# the first round is run once more at the start and not counted.
set -euo pipefail
runs=5 frames=200 cold=0 bins=() models=()
while [ $# -gt 0 ]; do
  case "$1" in
    -n) runs=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --cold) cold=1; shift ;;
    --bin) bins+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) models+=("$1"); shift ;;
  esac
done
[ ${#models[@]} -gt 0 ] || { echo "usage: $0 [-n RUNS] [--frames F] [--cold] [--bin PATH]... MODEL..." >&2; exit 2; }
[ ${#bins[@]} -gt 0 ] || bins=(target/release/linedraw)
for b in "${bins[@]}"; do [ -x "$b" ] || { echo "$b: not an executable (build it first)" >&2; exit 2; }; done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# One run: "load+prepare prepare-stages frame" on one line.
one() {
  "$1" bench --threads 2 --frames "$frames" "$2" 2>&1 | awk '
    /^load/ { load = $2 }
    /^prepare/ { prep = $2; sub(/^[^(]*/, ""); stages = $0 }
    /^per frame/ { for (i = 1; i <= NF; i++) if ($i == "=") frame = $(i + 1) }
    END { if (prep == "") exit 1; printf "%.2f|%s|%s\n", load + prep, stages, frame }'
}

for m in "${models[@]}"; do
  [ "$cold" = 1 ] || for b in "${bins[@]}"; do one "$b" "$m" > /dev/null; done
  for _ in $(seq "$runs"); do
    for i in "${!bins[@]}"; do
      [ "$cold" = 0 ] || sleep 5
      one "${bins[$i]}" "$m" >> "$out/$i.$(basename "$m")"
    done
  done
  for i in "${!bins[@]}"; do
    f="$out/$i.$(basename "$m")"
    best=$(sort -t'|' -k1 -n "$f" | head -1)
    med=$(sort -t'|' -k1 -n "$f" | awk -F'|' '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
    fbest=$(sort -t'|' -k3 -n "$f" | head -1 | cut -d'|' -f3)
    fmed=$(sort -t'|' -k3 -n "$f" | awk -F'|' '{a[NR] = $3} END {print a[int((NR + 1) / 2)]}')
    printf '%s  %s  (%d runs%s)\n  load + prepare  best %s ms, median %s ms  %s\n  per frame       best %s ms, median %s ms\n' \
      "${bins[$i]}" "$m" "$runs" "$([ "$cold" = 1 ] && echo ', cold')" \
      "${best%%|*}" "$med" "$(echo "$best" | cut -d'|' -f2)" "$fbest" "$fmed"
  done
done
