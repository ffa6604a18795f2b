#!/usr/bin/env bash
# System packages the tests need: Debian's chromium (the replay page is tested in a real
# headless browser, driven by Playwright for Python with executable_path=/usr/bin/chromium).
#
# What this changes on the system (the README says the same):
# - nothing at all when /usr/bin/chromium is already there;
# - otherwise, as root (through sudo when not root): `apt-get update` (refreshes the
#   package lists) and `apt-get install --no-install-recommends chromium`, which installs
#   chromium, chromium-common and the libraries they depend on (25 packages on Debian 12)
#   and no recommended package. It never upgrades an installed package: if installing
#   chromium would need an upgrade (say of systemd or perl), it stops and installs nothing.
set -euo pipefail
CHROMIUM=/usr/bin/chromium
if [ -x "$CHROMIUM" ]; then
  exit 0
fi
say() { echo "scripts/install-test-deps.sh: $*" >&2; }
if ! command -v apt-get >/dev/null; then
  say "$CHROMIUM is missing and this is not a Debian-like system (no apt-get); install"
  say "chromium there yourself, or tests/test_replay_browser.py is skipped"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
# Simulate first (-s changes nothing): an "Inst PKG [OLD-VERSION] ..." line is an upgrade.
plan=$(apt-get install -s --no-install-recommends chromium)
upgrades=$(printf '%s\n' "$plan" | awk '/^Inst [^ ]+ \[/ {print $2}' | tr '\n' ' ')
if [ -n "$upgrades" ]; then
  say "installing chromium would upgrade installed packages: ${upgrades}- not done."
  say "Install it yourself (apt-get install --no-install-recommends chromium), then rerun."
  exit 1
fi
say "installing chromium: $(printf '%s\n' "$plan" | grep -c '^Inst') new packages, no upgrades"
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends --no-upgrade chromium
