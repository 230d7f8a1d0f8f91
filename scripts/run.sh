#!/usr/bin/env bash
# The main job: installs whatever is missing (scripts/setup.sh), then runs the small default
# fluidised-bed case end to end (scripts/run_fluidised_bed.sh). Extra arguments go to it,
# e.g. scripts/run.sh --full, scripts/run.sh --bridge mpi.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMFOAM_WITH_PARAVIEW=1 "$ROOT/scripts/setup.sh"   # ParaView renders the picture of the run
exec "$ROOT/scripts/run_fluidised_bed.sh" "$@"
