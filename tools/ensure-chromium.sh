#!/usr/bin/env bash
# The viewer's browser test drives Chromium headless. Install Debian's package
# where this machine can (root, or password-less sudo, and apt); otherwise say
# how and leave the decision to the user (the test then fails naming it).
set -u
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$CHROMIUM" ] && exit 0
if command -v apt-get >/dev/null; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    if sudo -n true 2>/dev/null; then SUDO="sudo -n"; else SUDO=""; fi
  fi
  if [ "$(id -u)" -eq 0 ] || [ -n "$SUDO" ]; then
    echo "installing Chromium for the viewer's browser test (apt-get install chromium)" >&2
    $SUDO apt-get install -y --no-install-recommends chromium >/dev/null 2>&1 \
      || { $SUDO apt-get update >/dev/null && $SUDO apt-get install -y --no-install-recommends chromium >/dev/null; } \
      && [ -x "$CHROMIUM" ] && exit 0
  fi
fi
cat >&2 <<MSG
floodcrowd: no Chromium at $CHROMIUM, and this machine cannot install it without a password.
The viewer's browser test needs it: install it once with
    sudo apt-get install chromium        (Debian/Ubuntu)
or point CHROMIUM=/path/to/chromium at one you have. The other tests run regardless.
MSG
exit 0
