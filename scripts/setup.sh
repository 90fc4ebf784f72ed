#!/usr/bin/env bash
# Installs what a fresh Debian machine with Rust and Python 3 lacks for this project, and nothing
# it already has: libclang (bindgen, for fmi-sys's FMI 2.0 headers) and a Python venv in .venv
# with the tools of requirements.txt (FMPy, libcosimpy, pythonfmu). Safe to run repeatedly.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! dpkg -s libclang-dev >/dev/null 2>&1; then
    echo "setup: installing libclang-dev (needed by bindgen)"
    sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
    $sudo_cmd apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq libclang-dev >/dev/null
fi

stamp=.venv/.requirements
if [ ! -x .venv/bin/python ] || ! cmp -s requirements.txt "$stamp"; then
    echo "setup: creating .venv from requirements.txt"
    rm -rf .venv
    python3 -m venv .venv
    .venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
    cp requirements.txt "$stamp"
fi
