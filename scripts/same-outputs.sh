#!/usr/bin/env bash
# Every shipped output, byte for byte, for refactors that must not change a number: every
# study in studies/*.json run in full (`pushrod run`), every vehicle in studies/base/*.json
# simulated (`pushrod simulate`), every mechanism in studies/mechanisms/*.json analysed.
#
#   scripts/same-outputs.sh write DIR    # the outputs of this build into DIR (new)
#   scripts/same-outputs.sh check DIR    # the same into a temporary folder, then diff -r DIR
#
# Write DIR from the commit before a change, check it after: `check` fails, listing the files
# that differ, unless every file is byte-identical. The full run takes a few minutes
# (critical_speed_pareto is most of it). Environment: PUSHROD (default
# ${CARGO_TARGET_DIR:-target}/release/pushrod, built when missing), THREADS (default 2; the
# outputs do not depend on it).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib.sh
source scripts/lib.sh
script_init same-outputs

[[ $# == 2 && ($1 == write || $1 == check) ]] || die "usage: scripts/same-outputs.sh write|check DIR"
mode=$1
dir=$2
pushrod_binary

normalise() {
    local f
    for f in "$1"/run/*/evaluations.jsonl "$1"/run/*/*/evaluations.jsonl; do
        [[ -f $f ]] || continue
        sed -E -i 's/"time_s":[^,}]*,?//; s/,?"check":"[0-9a-f]+"//' "$f"
        sort -o "$f" "$f"
    done
    # study.json names the checkout's studies folder: the same in every checkout.
    for f in "$1"/run/*/study.json; do
        [[ -f $f ]] && sed -E -i "s#\"spec_dir\": \"$PWD/#\"spec_dir\": \"CHECKOUT/#" "$f"
    done
    for f in "$1"/run/*/run.json "$1"/run/*/*/run.json; do
        [[ -f $f ]] && sed -E -i '/"(started_unix_s|wall_s|case_time_total_s|cases_per_s)"/d' "$f"
    done
    return 0
}

produce() {
    local out=$1 spec name
    mkdir -p "$out/run" "$out/simulate" "$out/mechanism"
    for spec in studies/*.json; do
        name=$(basename "$spec" .json)
        log "run $spec"
        "$PUSHROD" run "$spec" --out "$out/run/$name" --threads "${THREADS:-2}" --quiet \
            > "$out/run/$name.stdout" 2> "$out/run/$name.stderr" || echo "exit $?" >> "$out/run/$name.stdout"
    done
    normalise "$out"
    for spec in studies/base/*.json; do
        name=$(basename "$spec" .json)
        log "simulate $spec"
        "$PUSHROD" simulate "$spec" --out "$out/simulate/$name" \
            > "$out/simulate/$name.stdout" 2> "$out/simulate/$name.stderr" || echo "exit $?" >> "$out/simulate/$name.stdout"
    done
    for spec in studies/mechanisms/*.json; do
        name=$(basename "$spec" .json)
        "$PUSHROD" mechanism "$spec" > "$out/mechanism/$name.json"
    done
}

# Messages name the output folder, so every build writes into the same place first (one
# check at a time: the lock waits for another's).
stage=/tmp/pushrod-same-outputs
exec 9> "$stage.lock"
flock 9
rm -rf "$stage"
case $mode in
write)
    [[ ! -e $dir ]] || die "$dir exists; give a new folder"
    produce "$stage"
    mv "$stage" "$dir"
    log "wrote $(find "$dir" -type f | wc -l) files to $dir"
    ;;
check)
    [[ -d $dir ]] || die "no folder $dir (make it with: scripts/same-outputs.sh write $dir)"
    produce "$stage"
    if diff -r -q "$dir" "$stage" > "$stage.diff"; then
        log "all $(find "$dir" -type f | wc -l) files byte-identical"
        rm -rf "$stage" "$stage.diff"
    else
        cat "$stage.diff" >&2
        die "outputs differ ($(wc -l < "$stage.diff") lines in $stage.diff; new outputs kept in $stage)"
    fi
    ;;
esac
