#!/bin/bash
# Run every cargo-fuzz target for SECONDS (default 60) each, JOBS (default 1) at a time, from
# the committed seeds in fuzz/seeds/<target>/ plus the working corpus fuzz/corpus/<target>/
# (not committed). One summary line per target: time, executions, corpus, outcome. A crash
# leaves its input in fuzz/artifacts/<target>/ and makes the script exit 1.
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`); says so and exits 0
# where they are missing. See reference/RELIABILITY.md.
set -u
secs=${1:-60}
jobs=${2:-1}
cd "$(dirname "$0")"
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    echo "fuzz: skipped: needs the nightly toolchain and cargo-fuzz (cargo +nightly fuzz --version failed)"
    exit 0
fi
# FUZZ_PROFILE=dev builds without optimisation: a quarter of the build time, for the short CI
# runs; the default, release, is what a campaign uses.
if [ "${FUZZ_PROFILE:-release}" = dev ]; then
    build_flag=--dev; profile=debug
else
    build_flag=-O; profile=release
fi
cargo +nightly fuzz build $build_flag >build.log 2>&1 || { tail -40 build.log; echo "fuzz: build failed"; exit 1; }
bin=target/$(rustc +nightly -vV | sed -n 's/^host: //p')/$profile
mkdir -p logs
run_one() {
    t=$1
    mkdir -p "corpus/$t"
    # The binary that `cargo fuzz build` made, run directly: no rebuild, no lock between jobs.
    mkdir -p "artifacts/$t"
    nice -n "${NICE:-10}" "$bin/$t" "corpus/$t" "seeds/$t" "interesting/$t" -artifact_prefix="artifacts/$t/" \
        -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        >"logs/$t.log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "logs/$t.log" | tail -1)
    units=$(ls "corpus/$t" | wc -l)
    if [ $rc -eq 0 ]; then outcome="no crash"; else outcome="FAILED (exit $rc): see fuzz/logs/$t.log, fuzz/artifacts/$t/"; fi
    echo "fuzz: $t: ${secs} s, ${execs:-?} executions, corpus $units inputs, $outcome"
    return $rc
}
status=0
running=0
for t in $(cargo +nightly fuzz list); do
    if [ "$jobs" -le 1 ]; then
        run_one "$t" || status=1
    else
        (run_one "$t") &
        running=$((running + 1))
        if [ $running -ge "$jobs" ]; then wait -n 2>/dev/null || wait; running=$((running - 1)); fi
    fi
done
wait
# With JOBS > 1 the exit codes are in the summary lines; look for FAILED.
if [ "$jobs" -gt 1 ] && grep -l "deadly signal\|panicked\|ERROR: libFuzzer" logs/*.log >/dev/null 2>&1; then
    status=1
fi
exit $status
