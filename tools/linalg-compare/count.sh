#!/usr/bin/env bash
# Instructions per call of each benchmark operation under callgrind: (Ir at 101 calls -
# Ir at 1 call) / 100. Needs valgrind and `cargo build --release --bin instructions`.
# Usage: bash count.sh [target dir, default target] > instructions.txt
set -euo pipefail
bin="${1:-target}/release/instructions"
ir() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$@" 2>&1 |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
per_call() {
    local one many
    one=$(ir "$@" 1)
    many=$(ir "$@" 101)
    echo $(((many - one) / 100))
}
for shape in "7 13" "13 7" "9 15" "30 134" "6 7"; do
    for kind in full deficient; do
        for op in pinv_ours pinv_nalgebra_svd pinv_faer_svd_scratch pinv_faer_qr_scratch \
            full_rank_ours full_rank_faer_svd_scratch; do
            # shellcheck disable=SC2086
            echo "$op ${shape/ /x} $kind $(per_call $op $shape $kind)"
        done
    done
done
for nk in "7 6" "30 24"; do
    for op in eigen_nalgebra eigen_faer_scratch; do
        # shellcheck disable=SC2086
        echo "$op ${nk/ /x} - $(per_call $op $nk full)"
    done
done
