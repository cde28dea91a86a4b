#!/usr/bin/env bash
# The twins across the paper's sweep (issue 35, item 7), into this directory beside the detail
# frequencies, one frequency at a time in a coarse-first order, so that a partial sweep
# already spans 5–30 Hz. Resumable: a finished frequency is skipped (`twins.json` here), an
# unfinished one continues from its committed pairs. Run from this directory:
#
#   ./sweep.sh                 # every frequency not yet finished, on one core
#   pdamp twins --figures . --frf ../sweep.csv   # exponent.csv's figure, when it has run
set -euo pipefail
cd "$(dirname "$0")"
ORDER="12.5 15 17.5 20 22.5 25 27.5 30 9 11 12 13 14 16 17 18 19 21 22 23 24 26 27 28 29
8.5 9.5 10.5 11.5 13.5 14.5 15.5 16.5 18.5 19.5 20.5 21.5 23.5 24.5 25.5 26.5 28.5 29.5
7.5 8 10 7 6.5 6 5.5 5"
for f in $ORDER; do
  pdamp twins --freqs "$f" --jobs 1 --out . >> "f-$f.log" 2>&1
done
