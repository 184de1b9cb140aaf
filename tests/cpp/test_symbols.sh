#!/bin/sh
# The shared library's ABI surface: it exports exactly the functions the header
# declares (no C++ or libstdc++ template symbols), under the version node
# DRILLCPP_<major>, and its soname carries the ABI major.
set -eu
lib="$1"; header="$2"; major="$3"
exported="$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TtWwVvDdBbRr]$/ {print $3}' | sed 's/@.*//' | sort -u)"
stray="$(printf '%s\n' "$exported" | grep -v '^drillcpp_' || true)"
if [ -n "$stray" ]; then echo "exported symbols outside drillcpp_*:"; echo "$stray"; exit 1; fi
declared="$(grep -o '^DRILLCPP_API [^(]*(' "$header" | sed 's/.*[ *]\(drillcpp_[a-z0-9_]*\)(/\1/' | sort -u)"
missing="$(printf '%s\n' "$declared" | while read -r f; do printf '%s\n' "$exported" | grep -qx "$f" || echo "$f"; done)"
if [ -n "$missing" ]; then echo "declared but not exported:"; echo "$missing"; exit 1; fi
extra="$(printf '%s\n' "$exported" | while read -r f; do printf '%s\n' "$declared" | grep -qx "$f" || echo "$f"; done)"
if [ -n "$extra" ]; then echo "exported but not declared:"; echo "$extra"; exit 1; fi
versions="$(objdump -T "$lib" | awk '/drillcpp_/ {print $(NF-1)}' | sort -u)"
[ "$versions" = "DRILLCPP_$major" ] || { echo "symbol versions: $versions (want DRILLCPP_$major)"; exit 1; }
soname="$(readelf -d "$lib" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')"
[ "$soname" = "libdrillcpp.so.$major" ] || { echo "soname $soname (want libdrillcpp.so.$major)"; exit 1; }
echo "$(printf '%s\n' "$exported" | wc -l) symbols, all declared, version DRILLCPP_$major, soname $soname"
