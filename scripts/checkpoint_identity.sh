#!/usr/bin/env bash
# scripts/checkpoint_identity.sh STORE REV...   the drawer_close flywheel at a small size, from the
# bases in STORE (drawer_open-primitives@v1, drawer_open-primitives-policy@v1), at each git revision
# in its own worktree and store copy; prints each final checkpoint's md5 and whether all are equal.
# A behaviour-neutral change (a refactor) must print "identical" (acquisition and training are
# deterministic: the trial buffer and caches are keyed by code version, so each revision recomputes).
set -euo pipefail
store=$(realpath "$1"); shift
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/insight-identity.XXXX)
export HF_HUB_OFFLINE=1 DO_NOT_TRACK=1 PREFECT_SERVER_ANALYTICS_ENABLED=false MUJOCO_GL=egl \
    OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PATH="$repo/.venv/bin:$PATH"
sums=()
for rev in "$@"; do
    sha=$(git -C "$repo" rev-parse --short "$rev")
    git -C "$repo" worktree add --detach "$work/wt-$sha" "$sha" >/dev/null
    cp -a "$store" "$work/store-$sha"
    (cd "$work/wt-$sha" && PYTHONPATH="$work/wt-$sha" PREFECT_HOME="$work/prefect-$sha" \
        python benchmarks/flywheel.py --skill drawer_close --base drawer_open-primitives@v1 \
        --checkpoint drawer_open-primitives-policy@v1 --store "$work/store-$sha" \
        --max-trials 40 --target 20 --retrain-steps 300 --eval 8 --retention 3) \
        > "$work/$sha.log" 2>&1
    sum=$(md5sum "$work/store-$sha/checkpoints/drawer_close-policy/v1/pretrained_model/model.safetensors" | cut -d' ' -f1)
    echo "$sha $sum  $(grep '^drawer_close \[' "$work/$sha.log" | cut -c1-120)"
    sums+=("$sum")
    git -C "$repo" worktree remove --force "$work/wt-$sha"
done
[ "$(printf '%s\n' "${sums[@]}" | sort -u | wc -l)" = 1 ] && echo identical || echo "checkpoints differ"
echo "logs: $work"
