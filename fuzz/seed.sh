#!/usr/bin/env bash
# Fills fuzz/seeds/<target>/ (not committed) with the fuzzers' starting points:
#   1. the small valid files of every format the fuzz tests mutate, and two small shapes written
#      in every format (crates/linedraw-core/examples/fuzz_seeds.rs);
#   2. the malformed-file corpus of crates/linedraw-core/tests/io_malformed.rs;
#   3. the CC0 shared models: spot (OBJ) and FlightHelmet (glTF JSON; its external buffer is not
#      read by the fuzzer, which gives every input a path in a folder that does not exist).
# Other shared models are licensed for research only: they are not seeds, so that nothing
# derived from them reaches the committed corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=fuzz/seeds
models=${LINEDRAW_MODELS:-../shared/models}
rm -rf "$seeds"
cargo run --release -q -p linedraw-core --example fuzz_seeds -- "$seeds"
malformed=$(mktemp -d); trap 'rm -rf "$malformed"' EXIT
LINEDRAW_MALFORMED_DIR="$malformed" cargo test --release -q -p linedraw-core --test io_malformed >/dev/null
for f in "$malformed"/*; do
    [ -f "$f" ] || continue
    case "${f##*.}" in
        ply|PLY) t=ply ;; obj) t=obj ;; off) t=off ;; stl) t=stl ;; gltf|glb) t=gltf ;; *) continue ;;
    esac
    mkdir -p "$seeds/$t" && cp "$f" "$seeds/$t/malformed-${f##*/}"
done
[ -f "$models/spot.obj" ] && cp "$models/spot.obj" "$seeds/obj/"
[ -f "$models/originals/spot.obj" ] && cp "$models/originals/spot.obj" "$seeds/obj/spot-original.obj"
[ -f "$models/gltf/FlightHelmet/FlightHelmet.gltf" ] && cp "$models/gltf/FlightHelmet/FlightHelmet.gltf" "$seeds/gltf/"
for t in ply obj off stl gltf; do
    echo "$t: $(ls "$seeds/$t" | wc -l) seeds"
done
