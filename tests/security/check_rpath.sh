#!/usr/bin/env bash
# No executable or shared object of the build carries an RPATH or RUNPATH with an empty or a
# relative entry (the loader would search the working directory or a folder relative to it).
#   check_rpath.sh BUILD_DIR
set -euo pipefail
build=$1
status=0
checked=0
while IFS= read -r -d '' f; do
    head -c 4 "$f" 2>/dev/null | grep -q $'\x7fELF' || continue
    checked=$((checked + 1))
    paths=$(readelf -d "$f" 2>/dev/null | sed -n 's/.*(R\(UN\)\?PATH).*\[\(.*\)\]/\2/p')
    [[ -z "$paths" ]] && continue
    IFS=':' read -r -a entries <<< "$paths:"
    # a trailing ':' gives an empty last field, which read drops; "$paths:" keeps it
    if [[ "$paths" == *: || "$paths" == :* || "$paths" == *::* ]]; then
        echo "rpath: $f has an empty entry: [$paths]"; status=1
    fi
    for e in "${entries[@]}"; do
        [[ -z "$e" || "$e" == /* || "$e" == '$ORIGIN'* ]] && continue
        echo "rpath: $f has a relative entry '$e': [$paths]"; status=1
    done
done < <(find "$build" -maxdepth 3 -type f \( -perm -u+x -o -name '*.so*' \) -not -path '*/CMakeFiles/*' -print0)
if [[ $checked -eq 0 ]]; then echo "rpath: no ELF files found under $build"; exit 1; fi
echo "rpath: $checked ELF files checked"
exit $status
