#!/usr/bin/env bash
# Runs every fuzz target for a bounded time.
#
#   launch_scripts/fuzz.sh [SECONDS]     # SECONDS per target, default 60
#
# Targets (fuzz/fuzz_targets/, all calling imc_ros2_dev::fuzzing): stream_decoder,
# json_line (imc_tool encode), mission_yaml (parse + validate), ros_request
# (PlanControl CDR + bridge validation), fence_config (bridge geofence YAML +
# geometry).
#
# With a nightly toolchain AND cargo-fuzz installed, runs real libFuzzer
# (`cargo +nightly fuzz run TARGET -- -max_total_time=SECONDS`). Otherwise it says
# so and runs the in-tree random-input driver (examples/fuzz_driver.rs: seeded
# random bytes and mutations of valid inputs, same entry points, execs/s reported).
# A crash input is saved (fuzz/artifacts/ or target/fuzz-crashes/); turn it into a
# regression test under tests/ with the input as a fixture file.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
SEED=${FUZZ_SEED:-1}
export CARGO_INCREMENTAL=0
TARGETS="stream_decoder json_line mission_yaml ros_request fence_config"

if rustup toolchain list 2>/dev/null | grep -q '^nightly' && cargo +nightly fuzz --version >/dev/null 2>&1; then
    echo "fuzz.sh: nightly + cargo-fuzz found: running libFuzzer, ${SECONDS_PER_TARGET}s per target"
    status=0
    for t in $TARGETS; do
        echo "== $t"
        cargo +nightly fuzz run "$t" -- -max_total_time="$SECONDS_PER_TARGET" || status=1
    done
    exit $status
fi

if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    echo "fuzz.sh: no nightly toolchain: cargo-fuzz (libFuzzer) cannot run here."
else
    echo "fuzz.sh: nightly found but cargo-fuzz is not installed (cargo install cargo-fuzz): libFuzzer not run."
fi
echo "fuzz.sh: running the in-tree random-input driver instead (NOT coverage-guided):"
echo "fuzz.sh: examples/fuzz_driver.rs, ${SECONDS_PER_TARGET}s per target, seed ${SEED}"
# FUZZ_PROFILE=dev skips the (slow) release build of all dependencies; execs/s are lower.
PROFILE=${FUZZ_PROFILE:-release}
echo "fuzz.sh: profile ${PROFILE}"
cargo run --profile "$PROFILE" --example fuzz_driver -- "$SECONDS_PER_TARGET" "$SEED"
