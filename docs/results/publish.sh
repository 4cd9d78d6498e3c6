#!/usr/bin/env bash
# Publishes a study into docs/results/: its report files into NAME/ (the JSON summary, the
# resolved spec and the ledger beside them, trials.jsonl gzip-packed); for the paper's study
# (NAME = paper, the default) README.md is then rewritten from them by write_readme.py.
#
#   docs/results/publish.sh STUDY_DIR COMMIT HOW.md
#
# STUDY_DIR is the study's --out directory, COMMIT the commit its trials ran at, HOW.md the
# paragraph saying how it was run (machine, nice, resumes, pauses), copied to paper/how.md.
# Run from the checkout; BHA_SERVER names the binary (default target/release/bha-server),
# BHA_SPEC the spec (default experiments/NAME.toml), BHA_PUBLISH_NAME the folder (default paper),
# BHA_RESULTS_DIR the folder it goes into (default docs/results; for tests). It
# runs `experiment --resume --format json` once more for the summary (a few seconds: the report
# is rewritten from the finished trials, and the ledger gains that invocation's line), and writes
# trial_generations.csv: the generations, threshold stop and evaluations of every trial.
set -euo pipefail
if [ $# -ne 3 ]; then
  sed -n '2,15p' "$0" >&2
  exit 2
fi
study=$1
commit=$2
how=$3
here=$(cd "$(dirname "$0")" && pwd)
name=${BHA_PUBLISH_NAME:-paper}
results=${BHA_RESULTS_DIR:-$here}
out="$results/$name"
server=${BHA_SERVER:-target/release/bha-server}
spec=${BHA_SPEC:-experiments/$name.toml}
[ -f "$study/experiment.toml" ] || { echo "$study: no experiment there (experiment.toml is missing)" >&2; exit 1; }
[ -f "$how" ] || { echo "$how: no such file" >&2; exit 1; }
summary=$(mktemp)
trap 'rm -f "$summary" "$summary.generations"' EXIT
"$server" experiment "$spec" --out "$study" --resume --format json > "$summary"
mkdir -p "$out"
for f in table2.csv table2.md table3.csv table3.md curves.csv robustness.csv stats.json report.md \
  figure3.png figure3.svg; do
  cp "$study/report/$f" "$out/$f"
done
# Figure 4 (robustness) exists only for a spec with a robustness set.
for f in figure4.png figure4.svg; do
  if [ -f "$study/report/$f" ]; then cp "$study/report/$f" "$out/$f"; fi
done
gzip -9n < "$study/report/trials.jsonl" > "$out/trials.jsonl.gz"
# The generations each trial ran (NEAT's fitness threshold ends a run early), from its checkpoint.
python3 "$here/study_trials.py" generations "$study" > "$summary.generations"
mv "$summary.generations" "$out/trial_generations.csv"
cp "$study/experiment.toml" "$study/invocations.jsonl" "$out/"
cp "$summary" "$out/summary.json"
[ "$(cd "$(dirname "$how")" && pwd)/$(basename "$how")" = "$out/how.md" ] || cp "$how" "$out/how.md"
if [ "$name" = paper ]; then
  python3 "$here/write_readme.py" "$out" "$commit" "$out/how.md" > "$results/README.md"
  echo "published $study into $out; README.md rewritten (commit $commit)" >&2
else
  echo "$commit" > "$out/commit.txt"
  echo "published $study into $out (commit $commit)" >&2
fi
