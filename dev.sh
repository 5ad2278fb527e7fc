#!/usr/bin/env bash
# One entry point for a fresh Debian/Ubuntu machine with Python 3.10+:
#   ./dev.sh demo   install what is missing, then render the bundled default demo to demo.png (replacing it)
#   ./dev.sh test   install what is missing (with the test tools), then run ruff, mypy and the test suite
# System packages it installs when missing (apt-get, with sudo when not root):
#   libegl1 libegl-mesa0 libgl1-mesa-dri (headless OpenGL through EGL on Mesa llvmpipe),
#   xvfb xdotool (window tests), chromium (the snapshot report is checked in a headless browser),
#   mesa-vulkan-drivers (lavapipe: the course template's WGSL runs on wgpu without a GPU), python3-venv.
set -euo pipefail
cd "$(dirname "$0")"

need_apt=()
for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri xvfb xdotool chromium mesa-vulkan-drivers; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
python3 -c "import ensurepip" >/dev/null 2>&1 || need_apt+=(python3-venv)
if [ ${#need_apt[@]} -gt 0 ]; then
    echo "dev.sh: installing system packages: ${need_apt[*]}"
    sudo_cmd=""
    [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
    $sudo_cmd apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi

python3 -c 'import sys; sys.exit(sys.version_info < (3, 10))' || { echo "dev.sh: Python 3.10+ is required" >&2; exit 2; }
[ -x .venv/bin/python ] || python3 -m venv .venv
extra=""
[ "${1:-}" = "test" ] && extra="[test,course]"
.venv/bin/python -m pip install -q --disable-pip-version-check -e ".${extra}"

case "${1:-}" in
    demo)
        # --force: an existing output is never replaced without it (README, "Existing outputs"), and this
        # command is meant to be run again.
        .venv/bin/shadertoy-local render -o demo.png --force
        ;;
    test)
        .venv/bin/ruff check shadertoy_local tests examples benchmarks scripts
        .venv/bin/mypy
        # pytest exits 5 when it collects no tests; set -e makes that a failure too.
        .venv/bin/python -m pytest "${@:2}"
        ;;
    *)
        echo "usage: ./dev.sh demo | test [pytest args]" >&2
        exit 2
        ;;
esac
