#!/usr/bin/env bash
# Instructions per call, counted by callgrind (repeatable whatever else the machine runs,
# unlike seconds), two ways, on ROBOT (iiwa14 or panda, bench/calls.py):
#
# - "in the extension": from the moment the interpreter hands a call to the extension
#   until it returns: the inclusive count of PyO3's trampoline (ours) or boost.python's
#   function::call (Pinocchio's), over a loop of 2N calls of bench/calls.py minus the same
#   loop of N calls (setup cancels), divided by N. Native: the same difference for the work
#   alone (our bindings' Rust-side timing loops; Pinocchio's computeFrameJacobian itself).
#   Overhead = per call - native. The interpreter's own part of a call is outside.
# - "from Python": the whole program's instructions, the same 2N - N difference per call,
#   less that of the same loop with an empty body: what the statement `chain.jacobian(q,
#   tip)` or `pin.computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)` costs
#   in a Python loop: the attribute lookups, the arguments, the call protocol (vectorcall
#   for PyO3, a tuple of arguments for boost.python), the extension, and freeing the
#   result array.
#
#   crates/python/bench/instructions.sh [PYTHON] [N] [ROBOT]   # PYTHON: a venv's python with multipoint and pin
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python="${1:-python3}"
n="${2:-2000}"
robot="${3:-iiwa14}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# One thread for OpenBLAS (numpy) and OpenMP: their spinning workers would add instructions
# that vary from run to run to the whole-program counts.
export PYTHONHASHSEED=0 OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# Runs calls.py $1 with $2 calls under callgrind into $out/$1.$2.
run() {
    [ -f "$out/$1.$2" ] || valgrind --tool=callgrind --callgrind-out-file="$out/$1.$2" \
        "$python" "$here/calls.py" "$1" "$2" "$robot" >/dev/null 2>"$out/log" || { cat "$out/log" >&2; exit 1; }
}
# Inclusive instructions of the functions matching $2 in the run of calls.py $1 with $3 calls.
count() {
    run "$1" "$3"
    callgrind_annotate --inclusive=yes "$out/$1.$3" 2>/dev/null | grep -E "$2" | awk '{gsub(",","",$1); s+=$1} END {print s+0}'
}
# The whole program's instructions in the run of calls.py $1 with $2 calls.
total() {
    run "$1" "$2"
    awk '/^(summary|totals):/ {print $2; exit}' "$out/$1.$2"
}
per_call() { echo $(( ($(count "$1" "$2" $(( 2 * n ))) - $(count "$1" "$2" "$n")) / n )); }
loop_call() { echo $(( ($(total "$1" $(( 2 * n ))) - $(total "$1" "$n")) / n )); }
ratio() { awk "BEGIN {printf \"%.3f\", $1 / $2}"; }
pyo3='\?\?\?:pyo3::impl_::trampoline::trampoline '
boost='\?\?\?:boost::python::objects::function::call\('
if [ "$robot" = iiwa14 ]; then whats="jacobian step_elbow step_obstacle"; else whats="jacobian"; fi
printf "In the extension (%s, %d calls):\n\n" "$robot" "$n"
printf "| %s | %s | %s | %s | %s | %s |\n|---|---|---|---|---|---|\n" "call ($robot)" "instructions per call" "/ Pinocchio's" "native" "overhead" "overhead / Pinocchio's"
pin_total=$(per_call pin_jacobian "$boost")
pin_native=$(per_call pin_jacobian '\?\?\?:void pinocchio::computeFrameJacobian<')
pin_over=$(( pin_total - pin_native ))
printf "| pin.computeFrameJacobian | %d | 1 | %d | %d | 1 |\n" "$pin_total" "$pin_native" "$pin_over"
for what in $whats; do
    total=$(per_call "$what" "$pyo3")
    native=$(per_call "native_$what" "$pyo3")
    over=$(( total - native ))
    printf "| %s | %d | %s | %d | %d | %s |\n" "$what" "$total" "$(ratio "$total" "$pin_total")" "$native" "$over" "$(ratio "$over" "$pin_over")"
done
empty=$(loop_call empty)
pin_loop=$(( $(loop_call pin_jacobian) - empty ))
ours_loop=$(( $(loop_call jacobian) - empty ))
printf "\nFrom Python (%s, %d calls; the empty loop's %d per iteration subtracted):\n\n" "$robot" "$n" "$empty"
printf "| %s | %s | %s |\n|---|---|---|\n" "statement ($robot)" "instructions per call" "/ Pinocchio's"
printf "| pin.computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED) | %d | 1 |\n" "$pin_loop"
printf "| chain.jacobian(q, tip) | %d | %s |\n" "$ours_loop" "$(ratio "$ours_loop" "$pin_loop")"
