#!/bin/sh
# Installs the library into a temporary prefix and builds the C example the
# way rig software would: cc app.c $(pkg-config --cflags --libs drillcpp).
set -eu
src="$1"; build="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
meson install -C "$build" --destdir "$prefix" --quiet >/dev/null
option() {
  meson introspect "$build" --buildoptions |
    python3 -c 'import json,sys; v = next(o["value"] for o in json.load(sys.stdin) if o["name"]==sys.argv[1]); print(",".join(v) if isinstance(v, list) else v)' "$1"
}
root="$prefix$(option prefix)"
# A sanitized build (make test-sanitize) links its runtime into the library:
# the application is built with the same -fsanitize flags, as rig software
# linking that build would be.
san="$(option b_sanitize)"
sanflags=""
[ "$san" = "none" ] || [ -z "$san" ] || sanflags="-fsanitize=$san"
pc="$(dirname "$(find "$root" -name drillcpp.pc | head -n1)")"
export PKG_CONFIG_PATH="$pc"
# The .pc file names the configured prefix; point it at the staged copy.
cflags="$(pkg-config --define-variable=prefix="$root" --cflags drillcpp)"
libs="$(pkg-config --define-variable=prefix="$root" --libs drillcpp)"
cc -std=c99 -Wall $sanflags -o "$prefix/app" "$src/examples/simulate.c" $cflags $libs -lm
LD_LIBRARY_PATH="$(pkg-config --define-variable=prefix="$root" --variable=libdir drillcpp)" "$prefix/app"
