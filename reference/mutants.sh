#!/usr/bin/env bash
# Mutation testing of pdamp's cores (issue 37; reference/MUTANTS.md): each listed file is
# mutated by cargo-mutants, and each mutant is built with the `mutants` profile and tested by
# the tests that state that file's invariants (the filter after the file). Run from the top
# of a checkout that nothing else edits (mutants are applied in place and restored):
#
#   cargo install --locked cargo-mutants
#   reference/mutants.sh                       # every file below
#   reference/mutants.sh src/analysis/zero_one.rs   # one of them
#
# Outcomes go to mutants-out/FILE/mutants.out/ (cargo-mutants' caught.txt, missed.txt, ...);
# `reference/mutants.sh --table` prints MUTANTS.md's rows from them.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--table" ]; then
  # A resumed run (--iterate) lists what earlier runs caught or found unviable in
  # previously_caught.txt, without saying which: the "earlier" column, counted as neither.
  echo "| file | mutants | tested now | caught | missed | unviable | timed out | earlier (caught or unviable) | caught of viable, now |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for d in mutants-out/*/mutants.out; do
    [ -f "$d/mutants.json" ] || continue
    count() { local n=0; [ -f "$d/$1" ] && n=$(grep -c . "$d/$1" || true); echo "${n:-0}"; }
    c=$(count caught.txt); m=$(count missed.txt); u=$(count unviable.txt); t=$(count timeout.txt)
    p=$(count previously_caught.txt)
    all=$(( $(grep -o '"genre"' "$d/mutants.json" | wc -l) + p ))
    file=$(grep -m1 -o '"file": *"[^"]*"' "$d/mutants.json" | sed 's/.*"\(src[^"]*\)"/\1/')
    viable=$((c + m + t))
    pct=$([ "$viable" -gt 0 ] && echo "$((100 * c / viable)) %" || echo "—")
    echo "| \`$file\` | $all | $((c + m + u + t)) | $c | $m | $u | $t | $p | $pct |"
  done
  exit 0
fi

# file | cargo test arguments selecting the tests that check it [| a quicker subset run first]
#
# With a third field, every mutant is first tested by that subset (the file's own unit
# tests, seconds), and only those it misses go on to the whole filter (`--iterate` retests
# what is not yet caught): a mutant the unit tests catch is caught by the filter too, which
# includes them, so the outcomes are the filter's, at a fraction of the cost where the
# filter holds a long physics test (energy: 100 s a mutant).
PLAN=(
  "src/analysis/zero_one.rs|--test witnesses_known_systems"
  "src/analysis/surrogate.rs|--lib --test witnesses_known_systems"
  "src/analysis/correlation.rs|--lib --test witnesses_scales"
  "src/analysis/predictability.rs|--lib --test witnesses_scales|--lib"
  "src/analysis/return_map.rs|--lib --test witnesses_scales|--lib"
  "src/analysis/fsle.rs|--test twins_known_systems"
  "src/analysis/verdict.rs|--lib"
  "src/dem/contact.rs|--lib --test contact_friction --test restitution --test energy"
  # Not yet run (issue 37's list); the filters are a first guess from what each test file
  # states it checks, so a mutant they miss is rerun against the whole suite before it is
  # called a gap.
  "src/dem/walls.rs|--lib --test contact_friction --test energy --test momentum --test empty_box --test step_errors"
  "src/dem/ledger.rs|--lib --test energy --test checkpoint"
  "src/dem/reference.rs|--lib --test energy --test momentum --test determinism --test empty_box --test step_errors|--lib"
  "src/dem/collide.rs|--lib --test restitution"
  "src/dem/observe.rs|--lib --test layers --test empty_box --test energy --test run_summary"
  "src/dem/stability.rs|--lib --test scene_validation --test short_runs --test chart|--lib"
  "src/sdof.rs|--lib --test energy --test empty_box|--lib"
  "src/scene.rs|--lib --test scene_validation --test hostile_input|--lib"
  "src/analysis/regime.rs|--lib --test regime --test section_shape --test short_runs"
  "src/analysis/record.rs|--lib --test record --test regime --test short_runs|--lib"
  "src/analysis/embed.rs|--lib --test analysis_known_systems --test analysis_errors|--lib"
  "src/analysis/series.rs|--lib --test analysis_errors --test analysis_known_systems|--lib"
  "src/analysis/mutual.rs|--lib --test analysis_known_systems --test analysis_errors|--lib"
  "src/analysis/boxgrid.rs|--lib --test analysis_neighbours --test analysis_fast --test analysis_known_systems|--lib"
  "src/analysis/windows.rs|--lib --test windows_records"
  "src/analysis/spectrum.rs|--lib --test analysis_known_systems --test analysis_errors|--lib"
  "src/analysis/amplitude.rs|--lib --test empty_box --test analysis_known_systems --test short_runs|--lib"
  "src/analysis/frf.rs|--lib --test frf_fit"
  "src/analysis/response.rs|--lib --test record --test regime --test short_runs|--lib"
  "src/analysis/fnn.rs|--lib --test analysis_known_systems --test analysis_errors --test analysis_fast --test analysis_neighbours|--lib"
  "src/analysis/lyapunov.rs|--lib --test analysis_known_systems --test analysis_errors --test analysis_fast --test analysis_neighbours --test section_shape|--lib"
  "src/analysis/poincare.rs|--lib --test analysis_known_systems --test section_shape --test regime|--lib"
  "src/dem/fast/lanes.rs|--lib --test fast_engine|--lib"
)

# One cargo-mutants run of FILE's mutants against the tests ARGS selects, into OUT.
mutate() {
  local file=$1 args=$2 out=$3
  echo "mutants: $file (cargo test $args)"
  # The filter goes to the build too (--cargo-arg), so that a mutant builds only the
  # test targets that run, not all sixty; --iterate skips what an earlier run caught, so an
  # interrupted run resumes.
  local test_args=()
  for a in $args; do test_args+=("--cargo-arg=$a"); done
  [ -f "$out/mutants.out/caught.txt" ] && test_args+=(--iterate)
  cargo mutants --in-place --profile mutants --no-shuffle --timeout 300 \
    -f "$file" -o "$out" "${test_args[@]}" || true   # missed mutants make cargo-mutants exit non-zero
}

for entry in "${PLAN[@]}"; do
  IFS='|' read -r file args first <<< "$entry"
  if [ $# -gt 0 ] && [[ " $* " != *" $file "* ]]; then continue; fi
  out="mutants-out/${file//\//_}"
  mkdir -p "$out"
  [ -n "$first" ] && mutate "$file" "$first" "$out"
  mutate "$file" "$args" "$out"
done
