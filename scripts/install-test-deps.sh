#!/usr/bin/env bash
# System packages the tests need: Debian's chromium (the replay page is tested in a real
# headless browser, driven by Playwright for Python with executable_path=/usr/bin/chromium).
set -euo pipefail
if [ ! -x /usr/bin/chromium ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium
fi
