#!/usr/bin/env bash
# The README's gallery: pictures made by the commands printed beside them.
#
#   scripts/gallery.sh [BIN]            # build (release), run every command, write
#                                       # docs/gallery/* and the README's gallery table
#   scripts/gallery.sh --check [BIN]    # run every command into a temporary folder and fail
#                                       # if the README's table is not the one this list makes
#                                       # (GALLERY_README=FILE checks another copy instead)
#
# BIN defaults to target/release/linedraw, built first with `cargo build --release -p linedraw`.
# The commands run exactly as printed (`linedraw` standing for BIN) in a scratch folder where
# each model they name is a link into the shared models ($LINEDRAW_MODELS, else
# ../shared/models); only CC0 models are shown (spot, FlightHelmet) besides the built-in
# shapes. An SVG output is shown as a PNG of the same file (rsvg-convert, white background)
# that links to it. PNGs are optimised losslessly with optipng where it is installed. --check
# compares commands and file names, not picture bytes.
set -euo pipefail
cd "$(dirname "$0")/.."

# The one list: output file | caption | command. Outputs are written to the current folder.
GALLERY=$(cat <<'LIST'
swirl.png|Contours and suggestive contours of the default shape, `builtin:swirl`|linedraw render -o swirl.png --size 640x480
swirl-ridges.png|Ridges (purple) and valleys (brown) along the swirl's folds|linedraw render builtin:swirl --eye 2,2.5,4.5 --lines c,ridge,valley -o swirl-ridges.png --size 640x480
swirl-apparent.png|Apparent ridges (Judd et al. 2007), the contours among them|linedraw render builtin:swirl --eye -2,2.5,4.5 --lines c,ar -o swirl-apparent.png --size 640x480
torus-isophotes.png|Isophotes over toon shading|linedraw render builtin:torus --eye 0,-4.5,4.5 --lines c,iso --niso 6 --shading toon -o torus-isophotes.png --size 640x480
spot-hidden.png|Hidden lines dashed (spot, CC0, Keenan Crane)|linedraw render spot.ply --eye 5,1,2 --hidden dashed -o spot-hidden.png --size 640x480
spot-gooch.png|Gooch shading under the lines|linedraw render spot.ply --eye 3,1.5,-4 --shading gooch -o spot-gooch.png --size 640x480
helmet.png|FlightHelmet (glTF, CC0, Khronos sample model): contours, suggestive contours, borders and creases|linedraw render FlightHelmet/FlightHelmet.gltf --eye 1.2,0.9,1.8 --lines c,sc,bdy,crease -o helmet.png --size 640x480
swirl-plotter.svg|A pen-plotter SVG: strokes joined, simplified and ordered, faint ones dropped (shown as PNG; click for the SVG)|linedraw render --plotter --width-mm 160 -o swirl-plotter.svg --size 640x480
LIST
)

check=false
if [ "${1:-}" = "--check" ]; then check=true; shift; fi
if [ -n "${1:-}" ]; then
    bin=$(realpath "$1")
else
    cargo build --release -p linedraw >&2
    bin=$(realpath target/release/linedraw)
fi
if ! $check && ! command -v rsvg-convert > /dev/null; then
    echo "gallery: rsvg-convert (Debian: librsvg2-bin) is needed to show SVG outputs as PNG" >&2
    exit 2
fi
models=${LINEDRAW_MODELS:-../shared/models}
if [ ! -d "$models" ]; then
    echo "gallery: models folder $models not found (set LINEDRAW_MODELS)" >&2
    exit 2
fi
models=$(realpath "$models")
repo=$(pwd)
gallery=docs/gallery
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# A model a command names, linked into the scratch folder under that name.
link_model() {
    case "$1" in
        spot.ply) ln -sf "$models/spot.ply" "$work/spot.ply" ;;
        FlightHelmet/*) ln -sfn "$models/gltf/FlightHelmet" "$work/FlightHelmet" ;;
    esac
}

# The picture shown for an output file: itself, or the PNG made of an SVG.
shown() {
    case "$1" in
        *.svg) echo "${1%.svg}.png" ;;
        *) echo "$1" ;;
    esac
}

table() {
    echo '<!-- Made by scripts/gallery.sh from its list of commands: edit the list there, then run it. -->'
    echo
    echo '| picture | command |'
    echo '|---|---|'
    while IFS='|' read -r file caption command; do
        img="<img src=\"$gallery/$(shown "$file")\" width=\"320\" alt=\"$file\">"
        if [ "$(shown "$file")" != "$file" ]; then img="<a href=\"$gallery/$file\">$img</a>"; fi
        echo "| $img | $caption<br>\`$command\` |"
    done <<< "$GALLERY"
}

while IFS='|' read -r file caption command; do
    read -ra words <<< "$command"
    for w in "${words[@]}"; do link_model "$w"; done
    echo "gallery: $command" >&2
    (cd "$work" && "$bin" "${words[@]:1}" > /dev/null) || {
        echo "gallery: FAILED: $command" >&2
        exit 1
    }
    [ -f "$work/$file" ] || { echo "gallery: $command did not write $file" >&2; exit 1; }
    if ! $check; then
        mkdir -p "$gallery"
        cp "$work/$file" "$gallery/$file"
        case "$file" in
            *.svg) rsvg-convert -b white -o "$gallery/$(shown "$file")" "$gallery/$file" ;;
        esac
        if command -v optipng > /dev/null; then optipng -quiet -o2 "$gallery/$(shown "$file")"; fi
    fi
done <<< "$GALLERY"

table > "$work/table.md"
readme_table() {
    awk '/<!-- gallery:end -->/ { on = 0 } on { print } /<!-- gallery:start -->/ { on = 1 }' "${GALLERY_README:-README.md}"
}
if $check; then
    status=0
    while IFS='|' read -r file _ _; do
        for f in "$file" "$(shown "$file")"; do
            [ -f "$gallery/$f" ] || { echo "gallery: $gallery/$f is missing (run scripts/gallery.sh)" >&2; status=1; }
        done
    done <<< "$GALLERY"
    if ! diff <(readme_table) "$work/table.md" > "$work/diff.txt"; then
        echo "gallery: ${GALLERY_README:-README.md}'s gallery table differs from scripts/gallery.sh's list (< README, > list); run scripts/gallery.sh:" >&2
        cat "$work/diff.txt" >&2
        status=1
    fi
    [ $status = 0 ] && echo "gallery: README.md's table matches the $(wc -l <<< "$GALLERY") commands, which all ran"
    exit $status
fi

grep -q '<!-- gallery:start -->' README.md && grep -q '<!-- gallery:end -->' README.md || {
    echo "gallery: README.md lacks the <!-- gallery:start --> / <!-- gallery:end --> markers" >&2
    exit 1
}
awk -v table="$work/table.md" '
    /<!-- gallery:start -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- gallery:end -->/ { skip = 0 }
    !skip { print }
' README.md > "$work/README.md"
cp "$work/README.md" "$repo/README.md.tmp" && mv "$repo/README.md.tmp" "$repo/README.md"
du -ch "$gallery"/*.png | tail -1 | sed 's/total/in PNG pictures/' >&2
echo "gallery: wrote $(wc -l <<< "$GALLERY") pictures to $gallery and the README's table" >&2
