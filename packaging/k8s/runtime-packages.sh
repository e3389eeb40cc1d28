#!/usr/bin/env bash
# Print the Debian packages that provide the shared libraries a binary loads, one per line, so
# that a runtime image installs exactly those (packaging/k8s/Dockerfile).
#
#   packaging/k8s/runtime-packages.sh /opt/graspforge/bin/graspforge
#
# Exit status 1 (naming the library) when a library belongs to no package: it would be missing in
# the runtime image.
set -euo pipefail
[ $# -eq 1 ] && [ -f "$1" ] && [ -x "$1" ] || {
    echo "usage: $0 BINARY" >&2
    exit 2
}
mapfile -t libs < <(ldd "$1" | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }')
[ ${#libs[@]} -gt 0 ] || exit 0

# Debian 12 merges /lib into /usr/lib, but dpkg records each file under the path its package
# shipped: ask for every library (ldd names the soname links, which packages ship) under both
# spellings, in one dpkg-query call (each call reads the whole file database).
spellings() {
    local p=$1
    echo "$p"
    case "$p" in
    /usr/*) echo "${p#/usr}" ;;
    *) echo "/usr$p" ;;
    esac
}
candidates=()
for lib in "${libs[@]}"; do
    mapfile -t -O "${#candidates[@]}" candidates < <(spellings "$lib")
done
# "package:arch: /path" per file found; files no package owns are only reported on stderr.
owners=$(dpkg-query -S "${candidates[@]}" 2>/dev/null || true)

declare -A owner_of=()
while IFS= read -r line; do
    [[ "$line" == *": /"* ]] || continue
    owner_of["${line#*: }"]=${line%%:*}
done <<<"$owners"

packages=()
for lib in "${libs[@]}"; do
    pkg=""
    while read -r cand; do
        if [ -n "${owner_of[$cand]:-}" ]; then
            pkg=${owner_of[$cand]}
            break
        fi
    done < <(spellings "$lib")
    if [ -z "$pkg" ]; then
        echo "runtime-packages: $lib belongs to no Debian package" >&2
        exit 1
    fi
    packages+=("$pkg")
done
printf '%s\n' "${packages[@]}" | sort -u
