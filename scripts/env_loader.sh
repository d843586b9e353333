#!/usr/bin/env bash
# roslaunch env-loader for a second machine (compare.launch machine:=...): the package's
# environment on that machine, then the node. Set VALVETRAIN_SETUP to its setup.bash if the
# workspace is elsewhere than next to this script.
setup=${VALVETRAIN_SETUP:-$(cd "$(dirname "$0")/.." && pwd)/build/devel/setup.bash}
# shellcheck disable=SC1090
source "$setup"
exec "$@"
