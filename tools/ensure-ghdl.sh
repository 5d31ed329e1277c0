#!/usr/bin/env bash
# Make sure GHDL is here. As root with apt-get, install Debian's packages
# (ghdl, and ghdl-llvm for the faster back end); otherwise say what is missing.
set -u
want_llvm=1
have() { command -v "$1" >/dev/null 2>&1; }
as_root() { [ "$(id -u)" = 0 ] && have apt-get; }
apt_install() {
  if [ ! -f /tmp/.scomp-apt-updated ]; then
    apt-get update -qq >/dev/null 2>&1 && touch /tmp/.scomp-apt-updated
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}
if ! have ghdl; then
  if as_root; then
    echo "setup: GHDL not found; installing Debian's ghdl ghdl-llvm ..." >&2
    apt_install ghdl ghdl-llvm || { echo "setup: apt-get install ghdl failed" >&2; exit 1; }
  else
    echo "setup: GHDL is missing. Install it, e.g. 'sudo apt-get install ghdl ghdl-llvm' (Debian/Ubuntu)." >&2
    exit 1
  fi
fi
if [ "$want_llvm" = 1 ] && ! have ghdl-llvm && [ ! -d /usr/lib/ghdl/llvm ]; then
  if as_root; then
    echo "setup: installing ghdl-llvm (the faster GHDL back end) ..." >&2
    apt_install ghdl-llvm || echo "setup: ghdl-llvm not installed; using the mcode back end (slower)" >&2
  else
    echo "setup: note: ghdl-llvm is not installed; the mcode back end works but is slower ('sudo apt-get install ghdl-llvm')." >&2
  fi
fi
exit 0
