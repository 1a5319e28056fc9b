#!/bin/sh
# Mesa's EGL and OSMesa for headless rendering (README.md, "Two commands"). Installs what is
# missing with apt-get when run as root on a Debian-like system; otherwise names what to install.
set -u
missing=""
have() { ldconfig -p 2>/dev/null | grep -q "$1"; }
have 'libEGL\.so\.1' || missing="$missing libegl1"
have 'libEGL_mesa\.so' || missing="$missing libegl-mesa0"
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || ls /usr/lib/dri/swrast_dri.so >/dev/null 2>&1 \
  || missing="$missing libgl1-mesa-dri"
have 'libOSMesa\.so' || missing="$missing libosmesa6"
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "system-deps: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null && apt-get install -y -qq --no-install-recommends $missing >/dev/null \
    && exit 0
  echo "system-deps: apt-get could not install$missing" >&2
  exit 1
fi
echo "system-deps: missing$missing; install them with: sudo apt-get install$missing" >&2
echo "system-deps: (rendering with the missing back end is refused with the same advice)" >&2
exit 0
