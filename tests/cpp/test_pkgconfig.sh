#!/bin/sh
# Installs the library into a temporary prefix and builds the C example the
# way rig software would: cc app.c $(pkg-config --cflags --libs drillcpp).
set -eu
src="$1"; build="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
meson install -C "$build" --destdir "$prefix" --quiet >/dev/null
root="$prefix$(meson introspect "$build" --buildoptions | python3 -c 'import json,sys; print(next(o["value"] for o in json.load(sys.stdin) if o["name"]=="prefix"))')"
pc="$(dirname "$(find "$root" -name drillcpp.pc | head -n1)")"
export PKG_CONFIG_PATH="$pc"
# The .pc file names the configured prefix; point it at the staged copy.
cflags="$(pkg-config --define-variable=prefix="$root" --cflags drillcpp)"
libs="$(pkg-config --define-variable=prefix="$root" --libs drillcpp)"
cc -std=c99 -Wall -o "$prefix/app" "$src/examples/simulate.c" $cflags $libs -lm
LD_LIBRARY_PATH="$(pkg-config --define-variable=prefix="$root" --variable=libdir drillcpp)" "$prefix/app"
