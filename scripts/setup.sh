#!/usr/bin/env bash
# demfoam setup: idempotent. Installs the Debian packages, fetches the OpenFOAM v1912
# source package (headers + wmake only), creates .venv with the Python dependencies and
# builds the solver into build/ (git-ignored). A second run with nothing changed is fast.
#   scripts/setup.sh            everything
#   DEMFOAM_SKIP_SOLVER=1 ...   Python side only
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
log() { printf '[setup] %s\n' "$*" >&2; }

APT_PKGS=(openfoam openmpi-bin libopenmpi-dev dpkg-dev g++ make flex libfl-dev zlib1g-dev)
[ "${DEMFOAM_WITH_PARAVIEW:-0}" = 1 ] && APT_PKGS+=(paraview python3-paraview xvfb fonts-dejavu-core)

need_apt=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need_apt+=("$p")
done
if [ "${#need_apt[@]}" -gt 0 ]; then
  if [ ! -f /etc/debian_version ] || ! command -v apt-get >/dev/null; then
    log "not a Debian system: install by hand: ${need_apt[*]} (OpenFOAM v1912, OpenMPI 4, gcc), then rerun"; exit 1
  fi
  if [ "$(id -u)" != 0 ]; then
    log "need root to install: sudo apt-get install -y ${need_apt[*]}   (then rerun this script)"; exit 1
  fi
  log "apt-get install ${need_apt[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=600 update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${need_apt[@]}" >/dev/null
fi

# --- OpenFOAM source tree for headers and wmake (Debian ships neither)
SRC_PARENT="$ROOT/build/openfoam-src"
FOAM_TREE="$SRC_PARENT/openfoam-1912.200626"
if [ "${DEMFOAM_SKIP_SOLVER:-0}" != 1 ] && [ ! -f "$FOAM_TREE/.demfoam-ready" ]; then
  if [ ! -d "$FOAM_TREE/src/OpenFOAM" ]; then
    if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/ ; then
      [ "$(id -u)" = 0 ] || { log "need root to enable deb-src in apt sources"; exit 1; }
      if [ -f /etc/apt/sources.list.d/debian.sources ]; then
        sed -i 's/^Types: deb$/Types: deb deb-src/' /etc/apt/sources.list.d/debian.sources
      else
        sed -n 's/^deb /deb-src /p' /etc/apt/sources.list > /etc/apt/sources.list.d/demfoam-src.list
      fi
      apt-get -o DPkg::Lock::Timeout=600 update -qq
    fi
    mkdir -p "$SRC_PARENT"
    log "apt-get source openfoam (headers and wmake)"
    (cd "$SRC_PARENT" && apt-get source -qq openfoam >/dev/null 2>&1) || { log "apt-get source openfoam failed"; exit 1; }
  fi
  # shellcheck source=/dev/null
  source "$ROOT/scripts/foam_env.sh" build
  (cd "$FOAM_TREE/wmake/src" && make -s >/dev/null)
  for lib in src/OpenFOAM src/OSspecific/POSIX src/finiteVolume src/meshTools; do
    (cd "$FOAM_TREE" && wmakeLnInclude -u "$lib" >/dev/null)
  done
  touch "$FOAM_TREE/.demfoam-ready"
fi

# --- Python virtual environment
VENV="$ROOT/.venv"
if [ ! -x "$VENV/bin/python" ]; then
  log "creating .venv"
  python3 -m venv "$VENV"
fi
STAMP="$VENV/.demfoam-deps"
if [ ! -f "$STAMP" ] || [ pyproject.toml -nt "$STAMP" ]; then
  log "pip install -e .[test]"
  "$VENV/bin/pip" install -q --upgrade pip >/dev/null
  "$VENV/bin/pip" install -q -e ".[test]"
  touch "$STAMP"
fi

# --- the solver
if [ "${DEMFOAM_SKIP_SOLVER:-0}" != 1 ] && [ -d "$ROOT/coupler/solver" ]; then
  source "$ROOT/scripts/foam_env.sh" build
  "$ROOT/coupler/solver/Allwmake" >&2
fi
log "ready"
