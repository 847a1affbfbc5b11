#!/usr/bin/env bash
# First contact, as a new user meets the project, looped to catch races.
#
#   tools/first_contact_loop.sh [RUNS] [PYTEST_RUNS]        (defaults: 30 and 3)
#
# 1. a fresh `git clone` of the committed HEAD into a temporary folder;
# 2. the README's set-up in a new virtual environment;
# 3. RUNS consecutive from-empty `snakemake --cores 2` runs (results/ and .snakemake/
#    removed before each), every one with a cold numba cache (NUMBA_CACHE_DIR pointing at
#    a new empty folder) and a CPU-bound process running beside it;
# 4. PYTEST_RUNS consecutive `python -m pytest -q` runs (the README's test command).
#
# Prints one line per run and a summary; exits non-zero if anything failed. The logs of
# failed runs are kept under $WORK/logs (WORK defaults to a new folder under /tmp).
set -uo pipefail

RUNS=${1:-30}
PYTEST_RUNS=${2:-3}
REPO=$(cd "$(dirname "$0")/.." && pwd)
WORK=${WORK:-$(mktemp -d /tmp/geldp-first-contact.XXXXXX)}
mkdir -p "$WORK/logs"
echo "first contact: clone of $(git -C "$REPO" rev-parse --short HEAD) in $WORK"

git clone -q "$REPO" "$WORK/clone" || exit 1
cd "$WORK/clone" || exit 1
t0=$(date +%s)
# the README's set-up, verbatim
if ! (python3 -m venv .venv && . .venv/bin/activate && pip install -q -r envs/requirements.txt && pip install -q -e .) \
        > "$WORK/logs/setup.log" 2>&1; then
    echo "set-up FAILED (log: $WORK/logs/setup.log)"; exit 1
fi
echo "set-up: $(( $(date +%s) - t0 )) s"
. .venv/bin/activate

# a CPU-bound process beside the runs (the machine has 2 cores: one stays busy)
python3 -c "while True: pass" &
LOAD=$!
trap 'kill $LOAD 2>/dev/null' EXIT

fail=0
times=()
for k in $(seq 1 "$RUNS"); do
    rm -rf results .snakemake
    export NUMBA_CACHE_DIR="$WORK/numba-cache-$k"   # cold: a new, empty folder
    mkdir -p "$NUMBA_CACHE_DIR"
    s=$(date +%s.%N)
    snakemake --cores 2 > "$WORK/logs/run-$k.log" 2>&1
    rc=$?
    e=$(python3 -c "print(f'{$(date +%s.%N) - $s:.1f}')")
    times+=("$e")
    if [ $rc -eq 0 ] && grep -q "steps (100%) done" "$WORK/logs/run-$k.log"; then
        echo "snakemake run $k/$RUNS: ok ($e s, cold numba cache, 1 core loaded)"
        rm -f "$WORK/logs/run-$k.log"
    else
        fail=$((fail + 1))
        echo "snakemake run $k/$RUNS: FAILED rc=$rc ($e s) -- $(grep -m1 -iE 'error|exception' "$WORK/logs/run-$k.log")"
    fi
    rm -rf "$NUMBA_CACHE_DIR"
done
kill $LOAD 2>/dev/null
unset NUMBA_CACHE_DIR
sorted=$(printf '%s\n' "${times[@]}" | sort -n | tr '\n' ' ')
echo "snakemake: $((RUNS - fail))/$RUNS from-empty runs succeeded, $fail failed; wall times (s, sorted): $sorted"

pfail=0
for k in $(seq 1 "$PYTEST_RUNS"); do
    s=$(date +%s)
    python -m pytest -q -p no:cacheprovider > "$WORK/logs/pytest-$k.log" 2>&1
    rc=$?
    summary=$(tail -1 "$WORK/logs/pytest-$k.log")
    if [ $rc -eq 0 ]; then
        echo "pytest run $k/$PYTEST_RUNS: green ($summary; $(( $(date +%s) - s )) s)"
    else
        pfail=$((pfail + 1))
        echo "pytest run $k/$PYTEST_RUNS: RED ($summary) log: $WORK/logs/pytest-$k.log"
    fi
done
echo "pytest: $((PYTEST_RUNS - pfail))/$PYTEST_RUNS consecutive runs green"
[ $fail -eq 0 ] && [ $pfail -eq 0 ]
