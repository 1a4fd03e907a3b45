# Sourced by cmake/quickstart.sh and .ci/run (not run on its own): points ccache at a cache
# that survives fresh clones. CCACHE_BASEDIR makes the paths ccache hashes relative to the
# source root, so a clone in a new folder hits the objects of the previous one; CCACHE_DIR
# stays at one fixed path (an existing CCACHE_DIR in the environment is kept).
valvesim_ccache_env() {
  local root=$1
  export CCACHE_BASEDIR="$root"
  if [ -z "${CCACHE_DIR:-}" ]; then
    if mkdir -p /var/cache/valvesim/ccache 2>/dev/null && [ -w /var/cache/valvesim/ccache ]; then
      CCACHE_DIR=/var/cache/valvesim/ccache
    else
      CCACHE_DIR="${HOME:-/tmp}/.cache/valvesim-ccache"
      mkdir -p "$CCACHE_DIR"
    fi
  fi
  export CCACHE_DIR
}
