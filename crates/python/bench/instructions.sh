#!/usr/bin/env bash
# Instructions per call from Python, counted by callgrind (repeatable whatever else the
# machine runs, unlike seconds): each loop of bench/calls.py at 2N calls minus the same at
# N calls, divided by N (setup and import cancel; PYTHONHASHSEED=0 keeps them equal), and
# the instructions inside the native work alone (the inclusive count of the Rust or C++
# function that does it, the same difference over N). Overhead = per call - native.
#
#   crates/python/bench/instructions.sh [PYTHON] [N]    # PYTHON: a venv's python with multipoint and pin
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python="${1:-python3}"
n="${2:-5000}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
total() { callgrind_annotate "$1" 2>/dev/null | awk '/PROGRAM TOTALS/ && !done {gsub(",","",$1); print $1; done=1}'; }
inclusive() { callgrind_annotate --inclusive=yes "$1" 2>/dev/null | grep -E "$2" | awk '{gsub(",","",$1); s+=$1} END {print s+0}'; }
export PYTHONHASHSEED=0
run() { valgrind --tool=callgrind --callgrind-out-file="$out/$1-$2" "$python" "$here/calls.py" "$1" "$2" >/dev/null 2>&1; }
printf "| what | instructions per call from Python | native | overhead |\n|---|---|---|---|\n"
for what in loop jacobian pin_jacobian crba pin_crba step_elbow step_obstacle; do
    run "$what" "$n"
    run "$what" "$(( 2 * n ))"
    per=$(( ($(total "$out/$what-$(( 2 * n ))") - $(total "$out/$what-$n")) / n ))
    case "$what" in
        jacobian) pattern='\?\?\?:kinematics::fk::fk |\?\?\?:kinematics::jacobian::jacobian_into ' ;;
        pin_jacobian) pattern='\?\?\?:void pinocchio::computeFrameJacobian<' ;;
        crba) pattern='\?\?\?:dynamics::crba::crba ' ;;
        pin_crba) pattern='\?\?\?:.*pinocchio::crba<' ;;
        step_*) pattern='\?\?\?:control::step::step ' ;;
        *) pattern='^$' ;;
    esac
    native=$(( ($(inclusive "$out/$what-$(( 2 * n ))" "$pattern") - $(inclusive "$out/$what-$n" "$pattern")) / n ))
    printf "| %s | %d | %d | %d |\n" "$what" "$per" "$native" "$(( per - native ))"
done
