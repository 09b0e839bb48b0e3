#!/bin/sh
# Install: `cmake --install` into a temporary prefix puts the program, the library, the headers,
# the man page and pneudrive.pc in place; the installed program runs; pkg-config finds the
# library through the (relocatable) .pc file and a small program builds and runs against it.
# usage: sh install.sh PNEUDRIVE SOURCE_DIR   (PNEUDRIVE lies at the top of the build tree)
set -u
BIN=$1
SRC=$2
BUILD=$(dirname "$BIN")
P=$(mktemp -d)
trap 'rm -rf "$P"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*"; }

if ! command -v cmake >/dev/null 2>&1; then echo "cmake not found; skipped"; exit 0; fi
if cmake --install "$BUILD" --prefix "$P/usr" >"$P/log" 2>&1; then ok "cmake --install"
else fail "cmake --install"; cat "$P/log"; exit 1; fi

for f in bin/pneudrive include/pneudrive/pneudrive.h include/pneudrive/report.h \
         include/pneudrive/output.h include/pneudrive/sim.h include/pneudrive/io.h \
         include/pneudrive/trace.h \
         share/man/man1/pneudrive.1; do
  [ -f "$P/usr/$f" ] && ok "installed $f" || fail "missing $f"
done
lib=$(find "$P/usr" -name 'libpneudrive.*' | head -1)
pc=$(find "$P/usr" -name pneudrive.pc | head -1)
[ -n "$lib" ] && ok "installed ${lib#$P/usr/}" || fail "no libpneudrive"
[ -n "$pc" ] && ok "installed ${pc#$P/usr/}" || { fail "no pneudrive.pc"; exit 1; }

v=$("$P/usr/bin/pneudrive" --version) && ok "installed program: $v" || fail "installed program does not run"
"$P/usr/bin/pneudrive" fmu "$SRC/examples/paper.json" -o "$P/paper.fmu" -q 2>"$P/err" && [ -s "$P/paper.fmu" ] &&
  ok "installed program finds the installed FMU binary" || fail "installed fmu: $(cat "$P/err")"
if command -v man >/dev/null 2>&1; then
  MANWIDTH=80 man -l "$P/usr/share/man/man1/pneudrive.1" 2>/dev/null | grep -q 'EXIT STATUS' &&
    ok "man page renders" || fail "man page does not render"
fi

if command -v pkg-config >/dev/null 2>&1; then
  export PKG_CONFIG_PATH
  PKG_CONFIG_PATH=$(dirname "$pc")${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}
  pv=$(pkg-config --modversion pneudrive) || fail "pkg-config does not find pneudrive"
  [ "pneudrive $pv" = "$v" ] && ok "pkg-config version $pv" || fail "pkg-config version '$pv' vs '$v'"
  inc=$(pkg-config --variable=includedir pneudrive)
  [ -f "$inc/pneudrive/pneudrive.h" ] && ok "pkg-config includedir is the install prefix's" ||
    fail "pkg-config includedir $inc"
  if command -v cc >/dev/null 2>&1; then
    cat > "$P/use.c" <<'EOF'
#include <pneudrive/pneudrive.h>
#include <stdio.h>
int main(void) {
  pneu_params p;
  pneu_params_default(&p);
  pneu_error err;
  if (pneu_params_validate(&p, &err)) return 1;
  printf("%s %s\n", PNEUDRIVE_VERSION_STRING, pneu_stage_name(PNEU_STAGE_BRAKING));
  return 0;
}
EOF
    libdir=$(pkg-config --variable=libdir pneudrive)
    # shared (the default -lpneudrive): the public API is all it exports
    # shellcheck disable=SC2046
    if cc -std=c17 "$P/use.c" -o "$P/use" $(pkg-config --cflags --libs pneudrive) \
        2>"$P/cc.log" && out=$(LD_LIBRARY_PATH="$libdir" "$P/use") &&
        [ "$out" = "${v#pneudrive } braking" ]; then
      ok "a program builds against the installed shared library: $out"
    else
      fail "building against the installed shared library"; cat "$P/cc.log"
    fi
    # static: libpneudrive.a and its dependencies (pkg-config --static)
    # shellcheck disable=SC2046
    if cc -std=c17 "$P/use.c" -o "$P/use_static" $(pkg-config --cflags pneudrive) \
        "$libdir/libpneudrive.a" $(pkg-config --static --libs pneudrive | sed 's/-lpneudrive//') \
        2>"$P/cc.log" && out=$(env -u LD_LIBRARY_PATH "$P/use_static") &&
        [ "$out" = "${v#pneudrive } braking" ]; then
      ok "a program builds against the installed static library: $out"
    else
      fail "building against the installed static library"; cat "$P/cc.log"
    fi
  fi
fi

[ "$fails" -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "all passed"
