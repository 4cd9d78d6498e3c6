#!/usr/bin/env bash
# Builds the Python package `bha` into a fresh virtual environment with one `pip install` and
# runs its pytest suite. Fails when the build or a test fails, and when no test ran (pytest's
# exit code 5). Called from .ci/run; usable by hand:
#
#   bash python/ci.sh            # a venv in a temporary directory, removed afterwards
#   BHA_VENV=/path bash python/ci.sh
#
# The paper's data (BHA_PAPER_DATA, else ../shared beside the checkout) adds the conformance and
# published-trial tests; without it they are skipped with a message.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python="${PYTHON:-python3}"
venv="${BHA_VENV:-}"
if [[ -z "$venv" ]]; then
    venv="$(mktemp -d)/venv"
    trap 'rm -rf "$(dirname "$venv")"' EXIT
fi

"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
# One command installs the package (maturin is fetched by pip as the build backend).
"$venv/bin/python" -m pip install --quiet "$here" pytest numpy pandas cma

# From the tests' folder with the venv's pytest script (not `python -m pytest`, which would put
# the working directory on sys.path): `import bha` must find the installed package, never the
# source folder python/bha without its compiled extension.
cd "$here/tests"
set +e
"$venv/bin/pytest" . -ra "$@"
status=$?
set -e
if [[ $status -eq 5 ]]; then
    echo "python/ci.sh: pytest collected no test: failing" >&2
    exit 1
fi
exit $status
