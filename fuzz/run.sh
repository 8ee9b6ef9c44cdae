#!/usr/bin/env bash
# Fuzzes every loader (or those named) for RUNS executions each (default 10 million), starting
# from the committed corpus and the seeds (fuzz/seed.sh), then adds to fuzz/corpus/<target>/
# the inputs found that reach new coverage (libFuzzer's -merge=1 into it). Needs the nightly toolchain and cargo-fuzz.
#
#   fuzz/run.sh [TARGET...]        # RUNS=10000000 MAX_LEN=4096 JOBS=1
#
# A crash, hang (over 10 s) or allocation above 2 GB stops the run with the input saved under
# fuzz/artifacts/<target>/; once fixed, copy it into fuzz/corpus/<target>/ so that the stable
# test suite replays it (crates/linedraw-core/tests/io_fuzz_corpus.rs).
set -euo pipefail
cd "$(dirname "$0")"
runs=${RUNS:-10000000}
max_len=${MAX_LEN:-4096}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ply obj off stl gltf)
[ -d seeds ] || bash seed.sh
opts=(-max_len="$max_len" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10)
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "work/$t" "seeds/$t"
    echo "== $t: $runs runs"
    cargo +nightly fuzz run -O "$t" "work/$t" "corpus/$t" "seeds/$t" -- \
        "${opts[@]}" -runs="$runs" -print_final_stats=1 2>&1 | grep -a -E "^(#[0-9]+ +DONE|stat::|==|SUMMARY|thread)" || true
    # A failed run leaves an artifact: stop before minimising.
    if ls "artifacts/$t"/* >/dev/null 2>&1; then
        echo "$t: findings in fuzz/artifacts/$t" >&2
        exit 1
    fi
    # libFuzzer's merge into the committed corpus: the inputs of this run that reach coverage
    # it lacks are added, and nothing is removed (so that a commit of it only adds files).
    before=$(ls "corpus/$t" | wc -l)
    cargo +nightly fuzz run -O "$t" "corpus/$t" "work/$t" -- "${opts[@]}" -merge=1 >/dev/null 2>&1
    echo "$t: $(( $(ls "corpus/$t" | wc -l) - before )) inputs added"
    echo "$t: corpus $(ls "corpus/$t" | wc -l) inputs, $(cat "corpus/$t"/* | wc -c) bytes"
done
