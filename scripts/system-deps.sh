#!/usr/bin/env bash
# The system packages the build and the tests use, from Debian's archive:
#   fonts-dejavu-core  plot labels (plots render without it, unlabelled)
#   libgdal-dev        S-57 cells and Kartverket's file geodatabases (the `gdal` feature)
#   gpsd gpsd-clients  the bridge's tests check its NMEA against gpsd and gpspipe
# Installs the missing ones when run as root where apt-get exists; otherwise prints the command
# that would and exits 0, so the build goes on (the tests that need a package then fail and
# say which). scripts/test.sh and .ci/run call it first.
set -euo pipefail
missing=()
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || missing+=(fonts-dejavu-core)
pkg-config --exists gdal 2>/dev/null || missing+=(libgdal-dev)
{ command -v gpsd || [ -x /usr/sbin/gpsd ]; } > /dev/null 2>&1 || missing+=(gpsd)
command -v gpspipe > /dev/null 2>&1 || missing+=(gpsd-clients)
[ ${#missing[@]} -gt 0 ] || exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get > /dev/null; then
  echo "system-deps: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" > /dev/null
else
  echo "system-deps: missing ${missing[*]}; install with: sudo apt-get install -y ${missing[*]}" >&2
fi
