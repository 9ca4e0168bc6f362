#!/usr/bin/env bash
# System prerequisites for the workbook: Python 3.11 and a headless OpenGL for MuJoCo.
# Installs missing Debian packages when it can (root + apt); otherwise stops and names them.
set -euo pipefail

need=()
python_bin="${PYTHON:-python3.11}"
command -v "$python_bin" >/dev/null 2>&1 || python_bin=python3
if ! "$python_bin" -c 'import sys, venv; assert sys.version_info[:2] == (3, 11)' 2>/dev/null; then
  echo "setup: Python 3.11 with venv is required (tried '$python_bin'); install python3.11 and python3.11-venv" >&2
  exit 1
fi
# EGL through Mesa is the default MuJoCo backend; OSMesa is the fallback.
has_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
if ! has_lib 'libEGL.so.1' || ! has_lib 'libEGL_mesa.so.0'; then
  if ! has_lib 'libOSMesa.so'; then need+=(libegl1 libegl-mesa0 libgl1-mesa-dri); fi
fi
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing ${need[*]} for headless MuJoCo rendering"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
  else
    echo "setup: headless rendering needs the Debian packages: ${need[*]} (or libosmesa6); install them and rerun" >&2
    exit 1
  fi
fi
echo "$python_bin"
