#!/usr/bin/env bash
# pdamp's analysis against TISEAN's `lyap_k`, `false_nearest` and `mutual`: the same input
# file, the same parameters, outputs compared to TISEAN's printed digits, times as ratios
# measured one after the other in this run (issue 19; reference/BENCHMARKS.md).
#
#   cargo build --release
#   TISEAN=/path/to/tisean/bin reference/bench-analysis.sh [out-dir]
#
# TISEAN has no package: build it from its source (3.0.1) and point TISEAN at the directory
# holding the three programs. Environment: PDAMP (default target/release/pdamp), THREADS
# (pdamp's thread counts to time, default "1 2"), REPEATS (best of, default 1), CASES (a
# subset of the case names below, default all), BIG=1 to add the 1e6-point cases.
# Output: a Markdown table on stdout; every program's output file in out-dir.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
PDAMP=${PDAMP:-$here/../target/release/pdamp}
TISEAN=${TISEAN:?set TISEAN to the directory holding lyap_k, false_nearest and mutual}
THREADS=${THREADS:-1 2}
REPEATS=${REPEATS:-1}
out=${1:-pdamp-out/bench-analysis}
mkdir -p "$out"
cd "$out"

# Inputs: one number per line, read by both programs.
column() { tail -n +"$2" "$1" | cut -d, -f"$3" > "$4"; }
[ -s lorenz.dat ] || { "$PDAMP" generate lorenz -n 100000 --dt 0.01 -o lorenz.csv; column lorenz.csv 3 2 lorenz.dat; }
[ -s henon.dat ] || { "$PDAMP" generate henon -n 100000 -o henon.csv; column henon.csv 3 2 henon.dat; }
# A DEM z_com series: the 13-Hz run at the paper's length, 40 samples per period.
[ -s dem.dat ] || column "$here/paper/long/f-013.000Hz/record-resampled.csv" 3 3 dem.dat
if [ "${BIG:-0}" = 1 ] && [ ! -s lorenz1e6.dat ]; then
    "$PDAMP" generate lorenz -n 1000000 --dt 0.01 -o lorenz1e6.csv; column lorenz1e6.csv 3 2 lorenz1e6.dat
fi

# case name | input | TISEAN program and options | pdamp method and options
cases=(
  "kantz-lorenz-large-eps|lorenz.dat|lyap_k -m3 -M3 -d17 -r0.2 -R2 -s50 -t100|lyapunov -m 3 -M 3 -d 17 -r 0.2 -R 2 -s 50 -t 100"
  "kantz-lorenz-default-eps|lorenz.dat|lyap_k -m3 -M3 -d17 -s50 -t100|lyapunov -m 3 -M 3 -d 17 -s 50 -t 100"
  "fnn-lorenz|lorenz.dat|false_nearest -m1 -M1,8 -d1|fnn -m 1 -M 8 -d 1 --dim-ratio 2"
  "mutual-lorenz|lorenz.dat|mutual -b16 -D20|mutual -b 16 -D 20"
  "kantz-henon|henon.dat|lyap_k -m2 -M2 -d1 -s20|lyapunov -m 2 -M 2 -d 1 -s 20"
  "fnn-henon|henon.dat|false_nearest -m1 -M1,5 -d1|fnn -m 1 -M 5 -d 1 --dim-ratio 2"
  "mutual-henon|henon.dat|mutual -b16 -D20|mutual -b 16 -D 20"
  "kantz-dem|dem.dat|lyap_k -m3 -M4 -d10 -s120 -t40|lyapunov -m 3 -M 4 -d 10 -s 120 -t 40"
  "fnn-dem|dem.dat|false_nearest -m1 -M1,6 -d1 -t10|fnn -m 1 -M 6 -d 1 -t 10 --dim-ratio 2"
  "mutual-dem|dem.dat|mutual -b16 -D80|mutual -b 16 -D 80"
)
if [ "${BIG:-0}" = 1 ]; then
  cases+=(
    "kantz-lorenz1e6-default-eps|lorenz1e6.dat|lyap_k -m3 -M3 -d17 -s50 -t100|lyapunov -m 3 -M 3 -d 17 -s 50 -t 100"
    "fnn-lorenz1e6|lorenz1e6.dat|false_nearest -m1 -M1,8 -d1|fnn -m 1 -M 8 -d 1 --dim-ratio 2"
    "mutual-lorenz1e6|lorenz1e6.dat|mutual -b16 -D20|mutual -b 16 -D 20"
  )
fi

# Best wall time of REPEATS runs of a command, seconds.
best() {
    local t best_t=""
    for _ in $(seq "$REPEATS"); do
        /usr/bin/time -f %e -o time.txt "$@" > /dev/null 2> stderr.txt || { cat stderr.txt >&2; return 1; }
        t=$(cat time.txt)
        if [ -z "$best_t" ] || awk -v a="$t" -v b="$best_t" 'BEGIN { exit !(a < b) }'; then best_t=$t; fi
    done
    echo "$best_t"
}

# Both files' numbers, comments and blank lines dropped, agree to TISEAN's printed digits
# (%e: 7 significant digits): prints "yes", or the first disagreement.
agree() {
    paste -d' ' <(grep -v '^#' "$1" | tr -s ' \t' '\n' | grep -v '^$') \
                <(grep -v '^#' "$2" | tr -s ' \t' '\n' | grep -v '^$') |
    awk 'NF != 2 { print "no (" NR ": lengths differ)"; bad = 1; exit }
         { a = $1 + 0; b = $2 + 0; tol = 5.000001e-7 * (b < 0 ? -b : b)
           if ((a - b > tol) || (b - a > tol)) { print "no (value " NR ": " $1 " vs " $2 ")"; bad = 1; exit } }
         END { if (!bad) print "yes (" NR " numbers)" }'
}

header="| case | TISEAN (s) |"
rule="|---|---|"
for t in $THREADS; do header+=" pdamp, $t thread(s) (s) | TISEAN / pdamp |"; rule+="---|---|"; done
echo "$header agree |"
echo "$rule---|"
for c in "${cases[@]}"; do
    IFS='|' read -r name input tisean ours <<< "$c"
    [ -n "${CASES:-}" ] && [[ " $CASES " != *" $name "* ]] && continue
    read -r prog opts <<< "$tisean"
    # shellcheck disable=SC2086
    t_tisean=$(best "$TISEAN/$prog" "$input" $opts -V0 -o "$name.tisean")
    row="| $name | $t_tisean |"
    for t in $THREADS; do
        threads=(); [[ $ours != mutual* ]] && threads=(--threads "$t")
        # shellcheck disable=SC2086
        t_ours=$(best "$PDAMP" analyze $ours "$input" "${threads[@]}" --csv "$name.pdamp")
        row+=" $t_ours | $(awk -v a="$t_tisean" -v b="$t_ours" 'BEGIN { printf "%.1f", a / b }') |"
    done
    echo "$row $(agree "$name.pdamp" "$name.tisean") |"
done
