#!/usr/bin/env bash
# Sets up a SkiROS2 workspace on Debian: apt packages, a venv with the pinned PyPI packages,
# the catkin build, and an environment file to source. Idempotent: a second run only checks.
set -euo pipefail

usage() {
    cat <<'EOF'
Usage: setup.sh [--help] [--force-build] [--planners] [--quiet]

Installs what the SkiROS2 workspace needs and builds it, outside the source tree:
  1. Debian packages listed in skiros2/skiros2/apt-packages.txt (with sudo when not root),
  2. a venv (--system-site-packages on /usr/bin/python3) with skiros2/skiros2/requirements.txt,
  3. the catkin build and devel spaces (catkin_make with the venv's python),
  4. an environment file that activates the venv and the devel space.
Each step is skipped when its inputs have not changed since the last run.

Options:
  --force-build   rebuild even when no package or message file changed
  --planners      also install the optional planner back ends (requirements-planners.txt: Fast Downward,
                  GPL, ~220 MB); test.sh passes it
  --quiet         print no progress
  --help          show this text

Environment:
  SKIROS2_HOME    where the venv and workspaces live (default: ~/.cache/skiros2)
  SKIROS2_WS      build/devel folder of this checkout (default: $SKIROS2_HOME/ws-<checkout id>)

The last line on standard output is the path of the environment file; afterwards:
  source "$SKIROS2_WS/env.sh"
EOF
}

force_build=0
planners=0
quiet=0
for arg in "$@"; do
    case "$arg" in
        -h|--help) usage; exit 0 ;;
        --force-build) force_build=1 ;;
        --planners) planners=1 ;;
        --quiet) quiet=1 ;;
        *) echo "setup.sh: unknown option '$arg' (see --help)" >&2; exit 2 ;;
    esac
done

say() { [ "$quiet" = 1 ] || echo "[skiros2 setup] $*" >&2; }
die() { echo "[skiros2 setup] ERROR: $*" >&2; exit 1; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
pkg_dir=$(dirname "$here")
src=$(cd "$pkg_dir/../.." && pwd)
[ -f "$src/CMakeLists.txt" ] && [ -d "$src/skiros2_msgs" ] || die "cannot find the source tree above $here"

export SKIROS2_HOME=${SKIROS2_HOME:-$HOME/.cache/skiros2}
checkout_id=$(printf '%s' "$src" | sha256sum | cut -c1-10)
export SKIROS2_WS=${SKIROS2_WS:-$SKIROS2_HOME/ws-$checkout_id}
# A SKIROS2_WS exported by the environment file of another checkout belongs to that checkout.
if [ -f "$SKIROS2_WS/env.sh" ] && ! grep -qF "export SKIROS2_SRC=\"$src\"" "$SKIROS2_WS/env.sh"; then
    say "SKIROS2_WS=$SKIROS2_WS is another checkout's build folder; using this checkout's own"
    export SKIROS2_WS=$SKIROS2_HOME/ws-$checkout_id
fi
venv=$SKIROS2_HOME/venv
mkdir -p "$SKIROS2_HOME" "$SKIROS2_WS"
log=$SKIROS2_WS/setup.log
: >"$log"

run_logged() {
    if ! "$@" >>"$log" 2>&1; then
        tail -n 40 "$log" >&2
        die "'$*' failed; full log: $log"
    fi
}

# 1. Debian packages ------------------------------------------------------------------------
mapfile -t apt_pkgs < <(grep -vE '^\s*(#|$)' "$pkg_dir/apt-packages.txt")
missing=()
for p in "${apt_pkgs[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    [ "$status" = "install ok installed" ] || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
    sudo_cmd=()
    [ "$(id -u)" = 0 ] || sudo_cmd=(sudo)
    say "installing ${#missing[@]} Debian packages (apt-get; this takes a minute or two)"
    run_logged "${sudo_cmd[@]}" apt-get update
    run_logged "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${apt_pkgs[@]}"
else
    say "Debian packages: all ${#apt_pkgs[@]} present"
fi

# 2. venv with the pinned PyPI packages -----------------------------------------------------
req=$pkg_dir/requirements.txt
if [ ! -x "$venv/bin/python3" ] || ! "$venv/bin/python3" -c 'import rospy' >/dev/null 2>&1; then
    say "creating venv $venv"
    rm -rf "$venv"
    run_logged /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
# pip_install FILE STAMP WHAT: installs the requirements FILE into the venv unless STAMP holds its hash.
pip_install() {
    local hash
    hash=$(sha256sum "$1" | cut -c1-16)
    if [ "$(cat "$venv/$2" 2>/dev/null)" != "$hash" ]; then
        say "installing $3 into the venv"
        run_logged "$venv/bin/python3" -m pip install --disable-pip-version-check --no-cache-dir -r "$1"
        echo "$hash" >"$venv/$2"
    else
        say "venv: $3 up to date"
    fi
}
pip_install "$req" .skiros2-requirements "the PyPI packages (pybullet is ~100 MB)"
if [ "$planners" = 1 ]; then
    pip_install "$pkg_dir/requirements-planners.txt" .skiros2-planners "the optional planners (Fast Downward, ~60 MB)"
fi

# 3. catkin build ---------------------------------------------------------------------------
# The build is redone when a file that cmake or message generation reads has changed.
build_inputs_hash=$(cd "$src" && find . -path ./.git -prune -o -type f \
        \( -name package.xml -o -name CMakeLists.txt -o -name setup.py -o -name '*.msg' -o -name '*.srv' \
           -o -name '*.action' -o -name '*.cmake' -o -name '*.em' -o -path '*/nodes/*' \) -print0 \
    | sort -z | xargs -0 sha256sum | sha256sum | cut -c1-16)
build_inputs_hash="$build_inputs_hash-$venv"
if [ "$force_build" = 1 ] || [ ! -f "$SKIROS2_WS/devel/setup.bash" ] \
        || [ "$(cat "$SKIROS2_WS/.skiros2-build" 2>/dev/null)" != "$build_inputs_hash" ]; then
    say "building the workspace (catkin_make) into $SKIROS2_WS"
    (
        export PYENV_VERSION=system
        export PATH="$venv/bin:$PATH"
        cd "$SKIROS2_WS"
        run_logged catkin_make --source "$src" --build "$SKIROS2_WS/build" \
            -DCATKIN_DEVEL_PREFIX="$SKIROS2_WS/devel" -DPYTHON_EXECUTABLE="$venv/bin/python3" \
            -DCMAKE_BUILD_TYPE=Release
    )
    echo "$build_inputs_hash" >"$SKIROS2_WS/.skiros2-build"
else
    say "build: up to date"
fi

# 4. environment file -----------------------------------------------------------------------
cat >"$SKIROS2_WS/env.sh.tmp" <<EOF
# SkiROS2 workspace environment, written by $here/setup.sh. Source it from bash.
export SKIROS2_HOME="$SKIROS2_HOME"
export SKIROS2_WS="$SKIROS2_WS"
export SKIROS2_SRC="$src"
# Debian's ROS modules import only in /usr/bin/python3 (or this venv on it), never in pyenv's.
export PYENV_VERSION=system
export VIRTUAL_ENV="$venv"
case ":\$PATH:" in *":$venv/bin:"*) ;; *) export PATH="$venv/bin:\$PATH" ;; esac
_skiros2_nounset=\${-//[^u]/}
set +u
source "$SKIROS2_WS/devel/setup.bash"
[ -n "\$_skiros2_nounset" ] && set -u
unset _skiros2_nounset
EOF
mv "$SKIROS2_WS/env.sh.tmp" "$SKIROS2_WS/env.sh"
say "ready: source $SKIROS2_WS/env.sh"
echo "$SKIROS2_WS/env.sh"
