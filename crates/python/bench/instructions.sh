#!/usr/bin/env bash
# Instructions per call, counted by callgrind (repeatable whatever else the machine runs,
# unlike seconds), from the moment the interpreter hands a call to the extension until it
# returns: the inclusive count of PyO3's trampoline (ours) or boost.python's
# function::call (Pinocchio's), over a loop of 2N calls of bench/calls.py minus the same
# loop of N calls (setup cancels), divided by N. Native: the same difference for the work
# alone (our bindings' Rust-side timing loops; Pinocchio's computeFrameJacobian itself).
# Overhead = per call - native. The interpreter's own part of a call (attribute lookup,
# vectorcall) is outside both counts, and alike for the two extensions.
#
#   crates/python/bench/instructions.sh [PYTHON] [N]    # PYTHON: a venv's python with multipoint and pin
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python="${1:-python3}"
n="${2:-2000}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export PYTHONHASHSEED=0
# Inclusive instructions of the functions matching $2 in the run of calls.py $1 with $3 calls.
count() {
    valgrind --tool=callgrind --callgrind-out-file="$out/run" "$python" "$here/calls.py" "$1" "$3" >/dev/null 2>&1
    callgrind_annotate --inclusive=yes "$out/run" 2>/dev/null | grep -E "$2" | awk '{gsub(",","",$1); s+=$1} END {print s+0}'
}
per_call() { echo $(( ($(count "$1" "$2" $(( 2 * n ))) - $(count "$1" "$2" "$n")) / n )); }
pyo3='\?\?\?:pyo3::impl_::trampoline::trampoline '
boost='\?\?\?:boost::python::objects::function::call\('
printf "| %s | %s | %s | %s | %s |\n|---|---|---|---|---|\n" "call (iiwa14)" "instructions per call" "native" "overhead" "overhead / Pinocchio's"
pin_total=$(per_call pin_jacobian "$boost")
pin_native=$(per_call pin_jacobian '\?\?\?:void pinocchio::computeFrameJacobian<')
pin_over=$(( pin_total - pin_native ))
printf "| pin.computeFrameJacobian | %d | %d | %d | 1 |\n" "$pin_total" "$pin_native" "$pin_over"
for what in jacobian step_elbow step_obstacle; do
    total=$(per_call "$what" "$pyo3")
    native=$(per_call "native_$what" "$pyo3")
    over=$(( total - native ))
    printf "| %s | %d | %d | %d | %s |\n" "$what" "$total" "$native" "$over" "$(awk "BEGIN {printf \"%.2f\", $over / $pin_over}")"
done
