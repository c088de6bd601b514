#!/usr/bin/env bash
# Clean `cargo build --release --timings` of three scratch crates that differ only in their
# dependencies: nalgebra + the solver; the same + faer without default features (what the
# solver would take); the same + faer with its defaults (rayon, rand, npy). The wall-clock
# difference is faer's compile cost. Usage: bash compile_time.sh [work dir, default a temp dir]
set -euo pipefail
solver="$(cd "$(dirname "$0")/../../crates/solver" && pwd)"
work="${1:-$(mktemp -d)}"
base="[package]
name = \"compile-time\"
version = \"0.0.0\"
edition = \"2024\"
[workspace]
[dependencies]
nalgebra = \"0.35\"
solver = { package = \"multipoint-solver\", path = \"$solver\" }"
declare -A extra=(
    [nalgebra]=""
    [faer]='faer = { version = "0.24.4", default-features = false, features = ["std"] }'
    [faer-default]='faer = "0.24.4"'
)
for v in nalgebra faer faer-default; do
    mkdir -p "$work/$v/src"
    printf '%s\n%s\n' "$base" "${extra[$v]}" >"$work/$v/Cargo.toml"
    echo 'pub fn f() {}' >"$work/$v/src/lib.rs"
    (cd "$work/$v" && cargo fetch -q)
done
for v in nalgebra faer faer-default; do
    cd "$work/$v"
    rm -rf target
    echo "$v: start $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)"
    start=$(date +%s.%N)
    cargo build --release --offline --timings -q
    end=$(date +%s.%N)
    echo "$v: $(echo "$end - $start" | bc) s wall, load after $(cut -d' ' -f1-3 /proc/loadavg)"
done
echo "per-crate times: $work/*/target/cargo-timings/cargo-timing.html"
