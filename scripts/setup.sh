#!/bin/sh
# Install every Debian package pneudrive needs to build, test, plot and benchmark (chromium and
# poppler-utils: tests/cli/report.sh renders the design report in a browser and reads its PDF),
# then build the FMU's static SUNDIALS and jansson from Debian's source packages into .deps/ (scripts/deps.sh;
# nothing to do the second time). Non-interactive; `apt-get update` at most once; as root
# directly, else with sudo, else print the exact command and stop.
set -eu
PKGS="build-essential cmake pkg-config dpkg-dev
libsundials-dev
libjansson-dev
libudunits2-dev libudunits2-data
libplplot-dev plplot-driver-cairo
libmatio-dev
libnlopt-dev
libgraphviz-dev fonts-dejavu-core
libmodbus-dev mbpoll
libxml2-dev libzip-dev
libopenmpi-dev openmpi-bin
libcmocka-dev zlib1g-dev
python3 python3-numpy python3-scipy
clang libclang-rt-14-dev valgrind
chromium poppler-utils"

missing=""
for p in $PKGS; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
if [ -z "$missing" ]; then
  exec sh "$(dirname "$0")/deps.sh"
fi

cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends$missing"
if [ "$(id -u)" -eq 0 ]; then
  sh -c "$cmd"
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  sudo sh -c "$cmd"
else
  echo "pneudrive setup: missing packages:$missing" >&2
  echo "run as root: $cmd" >&2
  exit 1
fi
exec sh "$(dirname "$0")/deps.sh"
