#!/usr/bin/env bash
# Builds the cargo-fuzz targets of grasp_core and runs each for SECONDS
# (default 30), printing the executions per target. Exits non-zero when a
# target crashes, panics, times out or runs out of memory; the input that did
# it is in fuzz/artifacts/<target>/ and the log in fuzz/logs/<target>.log.
#
#   fuzz/run.sh [SECONDS] [TARGET...]
#
# Only the stable toolchain exists here: RUSTC_BOOTSTRAP=1 lets cargo fuzz use
# the nightly flags it needs. FUZZ_SANITIZER=none runs without AddressSanitizer
# (when its runtime is missing); FUZZ_ARGS adds libFuzzer flags, e.g.
# FUZZ_ARGS="-fork=1 -ignore_crashes=1" to go on past a known crash.
set -uo pipefail

seconds=${1:-30}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(urdf sidecar solve mesh)
fi
sanitizer=${FUZZ_SANITIZER:-address}
here=$(cd "$(dirname "$0")" && pwd)
cd "$here" || exit 2
export RUSTC_BOOTSTRAP=1

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "cargo-fuzz is missing: cargo install cargo-fuzz" >&2
    exit 2
fi
cargo fuzz build --release --sanitizer "$sanitizer" || exit 2

# Seeds: the small hand-written ones committed in seeds/, plus the project's own
# hand files and, when present, the third-party URDFs in the shared assets (not
# copied into the repository).
seed_root=$(mktemp -d)
trap 'rm -rf "$seed_root"' EXIT
mkdir -p "$seed_root/urdf" "$seed_root/sidecar" "$seed_root/solve" "$seed_root/mesh"
cp seeds/urdf/* "$seed_root/urdf/" 2>/dev/null || true
cp ../crates/grasp_core/data/dlr_hand2/*.urdf "$seed_root/urdf/"
cp ../crates/grasp_core/data/dlr_hand2/*.toml ../tests/data/hands/*.toml "$seed_root/sidecar/"
shared=${PINCHGRASP_SHARED:-$here/../../shared}
if [ -d "$shared/assets/hands" ]; then
    cp "$shared"/assets/hands/*/urdf/*.urdf "$seed_root/urdf/"
    # Mesh seeds: the first byte selects the format (even: STL, odd: OBJ); small
    # collision meshes of the real hands.
    i=0
    while IFS= read -r -d '' f; do
        case "$f" in
        *.obj | *.OBJ) sel='\001' ;;
        *) sel='\000' ;;
        esac
        { printf "$sel"; cat "$f"; } >"$seed_root/mesh/seed_$i"
        i=$((i + 1))
    done < <(find "$shared"/assets/hands/*/urdf/meshes/collision "$shared"/assets/hands/ability_hand/urdf/models \
        -type f \( -iname '*.obj' -o -iname '*.stl' \) -size -64k -print0 2>/dev/null | head -z -n 24)
fi
printf '\001v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >"$seed_root/mesh/tetra.obj"

mkdir -p logs
status=0
printf '%-8s %12s %10s %8s  %s\n' target executions exec/s seconds result
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t"
    dirs=("corpus/$t")
    [ -n "$(ls -A "$seed_root/$t" 2>/dev/null)" ] && dirs+=("$seed_root/$t")
    dict=()
    [ -f "$t.dict" ] && dict=("-dict=$t.dict")
    found_before=$(find "artifacts/$t" -type f | wc -l)
    start=$(date +%s)
    cargo fuzz run --release --sanitizer "$sanitizer" "$t" "${dirs[@]}" -- \
        -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
        -print_final_stats=1 "${dict[@]}" ${FUZZ_ARGS:-} >"logs/$t.log" 2>&1
    rc=$?
    elapsed=$(($(date +%s) - start))
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1)
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1)
    if [ -z "$execs" ]; then # -fork mode prints no final stats: take the last status line
        last=$(grep -E '^#[0-9]+' "logs/$t.log" | tail -1)
        execs=$(echo "$last" | grep -oE '^#[0-9]+' | tr -d '#')
        [ -n "$execs" ] && rate=$((execs / (elapsed > 0 ? elapsed : 1)))
    fi
    found=$(($(find "artifacts/$t" -type f | wc -l) - found_before))
    if [ "$rc" -eq 0 ] && [ "$found" -eq 0 ]; then
        result=ok
    else
        result="CRASH (rc $rc, $found new artifacts): see fuzz/logs/$t.log and fuzz/artifacts/$t/"
        status=1
    fi
    printf '%-8s %12s %10s %8s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "$elapsed" "$result"
done
exit "$status"
