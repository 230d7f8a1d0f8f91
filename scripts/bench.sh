#!/usr/bin/env bash
# Usage: scripts/bench.sh NAME [--json] [--quick] | --list. Needs scripts/setup.sh to have run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/foam_env.sh"
exec "$ROOT/.venv/bin/python" "$ROOT/scripts/bench.py" "$@"
