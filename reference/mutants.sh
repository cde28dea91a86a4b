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
  echo "| file | mutants | tested | caught | missed | unviable | timed out | caught of viable |"
  echo "|---|---|---|---|---|---|---|---|"
  for d in mutants-out/*/mutants.out; do
    [ -f "$d/mutants.json" ] || continue
    count() { local n=0; [ -f "$d/$1" ] && n=$(grep -c . "$d/$1" || true); echo "${n:-0}"; }
    c=$(count caught.txt); m=$(count missed.txt); u=$(count unviable.txt); t=$(count timeout.txt)
    all=$(grep -o '"genre"' "$d/mutants.json" | wc -l)
    file=$(grep -o '"file": *"[^"]*"' "$d/mutants.json" | head -1 | sed 's/.*"\(src[^"]*\)"/\1/')
    viable=$((c + m + t))
    pct=$([ "$viable" -gt 0 ] && echo "$((100 * c / viable)) %" || echo "—")
    echo "| \`$file\` | $all | $((c + m + u + t)) | $c | $m | $u | $t | $pct |"
  done
  exit 0
fi

# file | cargo test arguments selecting the tests that check it
PLAN=(
  "src/analysis/zero_one.rs|--test witnesses_known_systems"
  "src/analysis/surrogate.rs|--lib --test witnesses_known_systems"
  "src/analysis/correlation.rs|--lib --test witnesses_scales"
  "src/analysis/predictability.rs|--test witnesses_scales"
  "src/analysis/return_map.rs|--test witnesses_scales"
  "src/analysis/fsle.rs|--test twins_known_systems"
  "src/analysis/verdict.rs|--lib"
  "src/dem/contact.rs|--lib --test contact_friction --test restitution --test energy"
)

for entry in "${PLAN[@]}"; do
  file=${entry%%|*}
  args=${entry#*|}
  if [ $# -gt 0 ] && [[ " $* " != *" $file "* ]]; then continue; fi
  out="mutants-out/${file//\//_}"
  mkdir -p "$out"
  echo "mutants: $file (cargo test $args)"
  # The filter goes to the build too (--cargo-arg), so that a mutant builds only the
  # test targets that run, not all sixty; --iterate skips what an earlier run caught, so an
  # interrupted run resumes.
  test_args=()
  for a in $args; do test_args+=("--cargo-arg=$a"); done
  [ -f "$out/mutants.out/caught.txt" ] && test_args+=(--iterate)
  cargo mutants --in-place --profile mutants --no-shuffle --timeout 300 \
    -f "$file" -o "$out" "${test_args[@]}" || true   # missed mutants make cargo-mutants exit non-zero
done
