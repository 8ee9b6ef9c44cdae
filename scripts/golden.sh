#!/usr/bin/env bash
# Output hashes of a linedraw binary, for refactors that must keep every output identical.
#
#   scripts/golden.sh [BIN] > hashes.txt      # BIN defaults to target/release/linedraw
#   scripts/golden.sh --check FILE [BIN]      # compare with recorded hashes; exit 1 on change
#
# Rows: `KIND MODEL CASE sha256`. `lines` rows hash each line type's TSV rows of `linedraw lines`
# on its own (all types extracted in one run, default view and one oblique view) and the JSON
# of every type but the principal highlights (which carry face and edge ids); `curvature` rows
# hash the per-vertex table; `render` rows hash PNG, SVG and PDF files for several option sets.
# Models: every PLY of the shared models folder ($LINEDRAW_MODELS, else ../shared/models) and
# the built-in shapes.
set -euo pipefail
cd "$(dirname "$0")/.."
check=""
if [ "${1:-}" = "--check" ]; then check=$2; shift 2; fi
bin=$(realpath "${1:-target/release/linedraw}")
models=${LINEDRAW_MODELS:-../shared/models}
all=c,sc,bdy,ridge,valley,ar,phr,phv,sh,k0,h0,dwkr,iso,topo,crease,material,isect,sil
nohl=c,sc,bdy,ridge,valley,ar,sh,k0,h0,dwkr,iso,topo,crease,material,isect,sil
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export bin tmp all nohl

one_model() {
    set -euo pipefail
    m=$1; name=$(basename "$m" .ply); d=$tmp/$name; mkdir -p "$d"
    for view in default oblique; do
        extra=()
        # The oblique eye is in units of the bounding radius: read centre and radius from info.
        if [ $view = oblique ]; then
            read -r cx cy cz r < <("$bin" info "$m" --format json | python3 -c 'import json,sys; j=json.load(sys.stdin); c=j["bounding_sphere"]["center"]; print(c[0],c[1],c[2],j["bounding_sphere"]["radius"])')
            extra=(--eye "$(python3 -c "print(f'{$cx+3*$r},{$cy+2*$r},{$cz+4*$r}')")")
        fi
        "$bin" lines "$m" --lines $all "${extra[@]}" > "$d/$view.tsv"
        for t in ${all//,/ }; do
            h=$(awk -v t="$t" '$1 == t' "$d/$view.tsv" | sha256sum | cut -c1-16)
            echo "lines $name $view:$t $h"
        done
        h=$("$bin" lines "$m" --lines $nohl "${extra[@]}" --format json | sha256sum | cut -c1-16)
        echo "lines $name $view:json-no-highlights $h"
    done
    h=$("$bin" curvature "$m" | sha256sum | cut -c1-16)
    echo "curvature $name table $h"
}
export -f one_model

render_cases() {
    m=$1; name=$(basename "$m" .ply); d=$tmp/r-$name; mkdir -p "$d"
    i=0
    while IFS='|' read -r ext opts; do
        i=$((i + 1))
        # shellcheck disable=SC2086
        "$bin" render "$m" -o "$d/$i.$ext" $opts >/dev/null 2>&1 || { echo "render $name $i:$ext:$opts FAILED"; continue; }
        echo "render $name $i:$ext:${opts// /_} $(sha256sum < "$d/$i.$ext" | cut -c1-16)"
    done <<'CASES'
png|
png|--hidden dashed --shading gooch
png|--hidden show --shading toon --lines c,sc,ridge,valley,iso
svg|
svg|--hidden dashed --taper --fill
svg|--hidden dashed --qi
svg|--visibility depth
svg|--plotter --width-mm 200
svg|--lines c,sc,bdy,crease,sil,topo --ortho
pdf|
pdf|--hidden dashed --page A3 --margin 15
CASES
}
export -f render_cases

run_all() {
    { ls "$models"/*.ply; echo builtin:blob; echo builtin:sphere; echo builtin:torus; echo builtin:swirl; } \
        | xargs -P 2 -I{} bash -c 'one_model {}'
    for m in "$models/stanford-bunny.ply" "$models/fandisk.ply" "$models/teapot.ply" builtin:blob builtin:torus builtin:swirl; do
        echo "$m"
    done | xargs -P 2 -I{} bash -c 'render_cases {}'
}

if [ -n "$check" ]; then
    run_all | sort > "$tmp/now.txt"
    if [ "$(wc -l < "$tmp/now.txt")" != "$(wc -l < "$check")" ]; then
        echo "warning: $(wc -l < "$tmp/now.txt") hashes now, $(wc -l < "$check") recorded" >&2
    fi
    if diff <(sort "$check") "$tmp/now.txt" > "$tmp/diff.txt"; then
        echo "all $(wc -l < "$tmp/now.txt") hashes equal $check"
    else
        echo "hashes that differ from $check (< recorded, > now):"; cat "$tmp/diff.txt"; exit 1
    fi
else
    run_all | sort
fi
