# Source me: sets the OpenFOAM environment for running Debian's binaries and, with the
# argument "build", for wmake against the source tree fetched by scripts/setup.sh.
_DEMFOAM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WM_PROJECT=OpenFOAM WM_PROJECT_VERSION=v1912
export WM_ARCH=linux64 WM_COMPILER=Gcc WM_COMPILER_TYPE=system WM_LABEL_SIZE=32
export WM_LABEL_OPTION=Int32 WM_PRECISION_OPTION=DP WM_COMPILE_OPTION=Opt
export WM_OPTIONS=linux64GccDPInt32Opt WM_MPLIB=SYSTEMOPENMPI WM_COMPILER_LIB_ARCH=64
export FOAM_USER_APPBIN="$_DEMFOAM_ROOT/build/bin"
export FOAM_USER_LIBBIN="$_DEMFOAM_ROOT/build/lib"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "${1:-}" = build ]; then
  export WM_PROJECT_DIR="$_DEMFOAM_ROOT/build/openfoam-src/openfoam-1912.200626"
  export WM_DIR="$WM_PROJECT_DIR/wmake"
  export WM_THIRD_PARTY_DIR="$WM_PROJECT_DIR/ThirdParty"
  export FOAM_SRC="$WM_PROJECT_DIR/src" FOAM_LIBBIN=/usr/lib
  case ":$PATH:" in *":$WM_DIR:"*) ;; *) export PATH="$PATH:$WM_DIR";; esac
else
  export WM_PROJECT_DIR=/usr/share/openfoam
fi
case ":$PATH:" in *":$FOAM_USER_APPBIN:"*) ;; *) export PATH="$FOAM_USER_APPBIN:$PATH";; esac
