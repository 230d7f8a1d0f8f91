#!/usr/bin/env bash
# Usage: scripts/advise.sh CASE [--json]   (CASE: case directory, demDict.json or DEM settings JSON)
# Prints the dimensionless numbers, time steps and contact-law choice of dem/advisor.py.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m dem.advisor "$@"
