# Shared by every script (sourced, not run): the repository root, paths made absolute against
# the caller's directory, and the one release build they all use.
#
# The scripts never change directory: a path on their command line means what it means where
# the caller stands. The build is the same in every script, so that running one never swaps
# another's binaries: GDAL (S-57 cells, Kartverket's file geodatabases) is in it whenever
# pkg-config finds GDAL's development files (apt-get install -y libgdal-dev).
#   FAIRWAY_GDAL=0  build without GDAL even if it is installed
#   FAIRWAY_GDAL=1  fail if GDAL is not installed
#   FAIRWAY_BIN_DIR=DIR  (all but test.sh) use the binaries in DIR as they are, build nothing

fairway_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# fairway_abs PATH: PATH made absolute against the caller's directory.
fairway_abs() {
  case "$1" in
    /*) printf '%s\n' "$1" ;;
    *)  printf '%s/%s\n' "$PWD" "$1" ;;
  esac
}

# A relative CARGO_TARGET_DIR means the caller's directory too (cargo runs in the root).
if [ -n "${CARGO_TARGET_DIR:-}" ]; then
  CARGO_TARGET_DIR=$(fairway_abs "$CARGO_TARGET_DIR")
  export CARGO_TARGET_DIR
fi
fairway_release_dir=${CARGO_TARGET_DIR:-$fairway_root/target}/release

# Sets the array fairway_features: the cargo feature flags of the build (see the top).
fairway_detect_features() {
  fairway_features=()
  case "${FAIRWAY_GDAL:-}" in
    0) return 0 ;;
    ""|1) ;;
    *) echo "error: FAIRWAY_GDAL=${FAIRWAY_GDAL}: expected 0 or 1" >&2; exit 2 ;;
  esac
  if pkg-config --exists gdal 2>/dev/null; then
    fairway_features=(--features fairway-charts/gdal)
  elif [ "${FAIRWAY_GDAL:-}" = 1 ]; then
    echo "error: FAIRWAY_GDAL=1 but pkg-config finds no GDAL: apt-get install -y libgdal-dev" >&2
    exit 2
  fi
}

# fairway_cargo SUBCOMMAND ARGS...: cargo in the repository root, the build's features right
# after the subcommand (so ARGS may end in `-- test arguments`).
fairway_cargo() {
  fairway_detect_features
  local sub=$1
  shift
  (cd "$fairway_root" && cargo "$sub" "${fairway_features[@]}" "$@")
}

# fairway_build LABEL: builds the release binaries (cargo rebuilds only what changed) and sets
# $bin to their folder; with FAIRWAY_BIN_DIR, $bin is that (made absolute), and nothing is
# built. LABEL prefixes the messages.
fairway_build() {
  if [ -n "${FAIRWAY_BIN_DIR:-}" ]; then
    bin=$(fairway_abs "$FAIRWAY_BIN_DIR")
    return
  fi
  if ! fairway_cargo build --release --quiet --bins; then
    echo "$1: error: the build failed" >&2
    exit 1
  fi
  bin=$fairway_release_dir
}
