#!/usr/bin/env bash
# The main job: installs whatever is missing (scripts/setup.sh), then runs the small default
# fluidised-bed case end to end (scripts/run_fluidised_bed.sh). Extra arguments go to it,
# e.g. scripts/run.sh --full, scripts/run.sh --bridge mpi.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh"
exec "$ROOT/scripts/run_fluidised_bed.sh" "$@"
