#!/usr/bin/env bash
# Carries a study that takes more than one session from one machine to the next: `save` packs
# what `experiment --resume` needs of a study directory (the resolved spec, the ledger, and every
# trial's config, morphologies, checkpoint and generations.csv; not the files a trial derives from
# its checkpoint) into docs/results/NAME/parts/study.tar.xz, `restore` unpacks it into a fresh
# study directory, where the same spec at the same commit continues it.
#
#   docs/results/parts.sh save STUDY_DIR NAME      # at the end of a session
#   docs/results/parts.sh restore NAME STUDY_DIR   # on the next machine, then `experiment --out STUDY_DIR`
#   docs/results/parts.sh status NAME              # per cell: trials finished, generations, best fitness
#
# The archive holds finished trials and the last checkpoint of unfinished ones; docs/results/NAME/
# how.md says at which commit they ran and how. publish.sh makes the published files from the
# whole study; the archive is removed then. BHA_RESULTS_DIR replaces docs/results (for tests).
set -euo pipefail
usage() {
  sed -n '2,14p' "$0" >&2
  exit 2
}
[ $# -eq 3 ] || { [ $# -eq 2 ] && [ "$1" = status ]; } || usage
here=${BHA_RESULTS_DIR:-$(cd "$(dirname "$0")" && pwd)}
case $1 in
  save)
    study=$2
    name=$3
    [ -f "$study/experiment.toml" ] || { echo "$study: no experiment there (experiment.toml is missing)" >&2; exit 1; }
    parts="$here/$name/parts"
    mkdir -p "$parts"
    tmp=$(mktemp "$parts/.study.XXXXXX")
    trap 'rm -f "$tmp"' EXIT
    (cd "$study" && find . -maxdepth 1 -type f \( -name experiment.toml -o -name spec.toml -o -name invocations.jsonl \) \
      && find trials -type f \( -name config.toml -o -name morphologies.json -o -name checkpoint.json -o -name generations.csv \)) \
      | LC_ALL=C sort > "$tmp.list"
    tar -C "$study" --owner=0 --group=0 --numeric-owner --mtime=@0 -cf - -T "$tmp.list" | xz -9 > "$tmp"
    rm -f "$tmp.list"
    mv "$tmp" "$parts/study.tar.xz"
    trap - EXIT
    echo "saved $study into $parts/study.tar.xz ($(wc -c < "$parts/study.tar.xz") bytes)" >&2
    ;;
  restore)
    name=$2
    study=$3
    archive="$here/$name/parts/study.tar.xz"
    [ -f "$archive" ] || { echo "$archive: no such file (nothing saved for $name)" >&2; exit 1; }
    if [ -e "$study" ] && [ -n "$(ls -A "$study")" ]; then
      echo "$study: not empty; restore into a new directory" >&2
      exit 1
    fi
    mkdir -p "$study"
    xz -dc "$archive" | tar -C "$study" -xf -
    echo "restored $archive into $study" >&2
    ;;
  status)
    name=$2
    archive="$here/$name/parts/study.tar.xz"
    [ -f "$archive" ] || { echo "$archive: no such file (nothing saved for $name)" >&2; exit 1; }
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    xz -dc "$archive" | tar -C "$tmp" -xf -
    python3 "$(dirname "$0")/study_trials.py" status "$tmp"
    ;;
  *) usage ;;
esac
