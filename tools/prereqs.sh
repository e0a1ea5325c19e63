#!/usr/bin/env bash
# The system programs `make test` and `make demo` need, checked before anything else (issue 19):
#   dot       (graphviz: dfc render / view, tests/viz)
#   chromium  (dfc view / report in a browser, the playwright tests)
#   a C compiler (cc, gcc or clang; $CC): optional, a warning only (--with-cc: required, as in CI)
# What is missing is installed where this may (root, apt-get present, DFC_NO_INSTALL unset or empty);
# otherwise the script stops at once with ONE line on stderr naming what to install, and exits 1.
# Bash builtins only, so that the check itself needs nothing but bash.
set -u
with_cc=0
[ "${1:-}" = "--with-cc" ] && with_cc=1

have_cc() {
  { [ -n "${CC:-}" ] && command -v "$CC"; } || command -v cc || command -v gcc || command -v clang
} >/dev/null 2>&1

check() {  # fills programs=() and packages=() with what is missing
  programs=() packages=()
  command -v dot >/dev/null 2>&1 || { programs+=("dot (graphviz)"); packages+=(graphviz); }
  command -v chromium >/dev/null 2>&1 || { programs+=(chromium); packages+=(chromium); }
  if [ "$with_cc" = 1 ] && ! have_cc; then programs+=("a C compiler"); packages+=(gcc libc6-dev); fi
}

check
if [ ${#packages[@]} -gt 0 ] && [ -z "${DFC_NO_INSTALL:-}" ] && [ "$(id -u 2>/dev/null)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "prereqs: installing ${packages[*]} with apt-get" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null && apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
  check
fi
if [ ${#packages[@]} -gt 0 ]; then
  listed=$(IFS=,; echo "${programs[*]}")
  echo "error: missing ${listed//,/, }: install them first (Debian/Ubuntu: sudo apt-get install ${packages[*]}), then run make again" >&2
  exit 1
fi
have_cc || echo "warning: no C compiler (cc, gcc or clang): dfc steps with NumPy only (slower) and the native-step tests fail; install gcc" >&2
exit 0
