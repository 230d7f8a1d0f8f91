#!/usr/bin/env bash
# Sets up whatever is missing (scripts/setup.sh), then runs the default test suite.
# Extra arguments go to pytest, e.g. scripts/test.sh -m slow  or  scripts/test.sh -k ergun
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export DEMFOAM_WITH_PARAVIEW=1   # the ParaView test must run, not skip
"$ROOT/scripts/setup.sh"
source "$ROOT/scripts/foam_env.sh"
cd "$ROOT"
exec .venv/bin/python -m pytest -q -p no:cacheprovider "$@"
