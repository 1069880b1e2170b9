#!/usr/bin/env bash
# The layering of ARCHITECTURE.md, checked on the sources: every library folder includes only the
# project folders below it and only the external libraries its row names. Prints each violation as
# file:line and exits 1 if there is one. Used by .ci/run; runs in a second.
set -euo pipefail
cd "$(dirname "$0")/.."

# folder | project folders it may include | external libraries it may include (path prefixes)
rules=(
  "pif|pif|"
  "pif/io|pif pif/io|OpenEXR/ Imath/ zstd nlohmann/ opencv2/ png.h jpeglib.h tiffio.h"
  "geometry|geometry|"
  "dataset|pif pif/io dataset|nlohmann/"
  "synth|pif pif/io geometry synth|OpenEXR/ nlohmann/ opencv2/"
  "calibration|pif pif/io geometry calibration|ceres/ nlohmann/ opencv2/"
  "tracker|pif pif/io geometry tracker|ceres/ nlohmann/"
  "capture|pif pif/io geometry dataset calibration tracker capture|ceres/ nlohmann/ opencv2/ libcamera/ linux/videodev2"
  "viewer|pif pif/io dataset viewer|Imath/ httplib nlohmann/"
  "eval|pif pif/io geometry dataset synth calibration tracker capture eval|ceres/ nlohmann/ opencv2/"
)
# The external libraries the check knows; a header outside this list (the C++ and C standard
# libraries, POSIX, Eigen) is allowed everywhere.
known_external="png.h jpeglib.h tiffio.h opencv2/ ceres/ OpenEXR/ Imath/ Imf zstd libcamera/ linux/videodev2 nlohmann/ CLI/ httplib benchmark/ gtest/ gmock/"

bad=0
for rule in "${rules[@]}"; do
  IFS='|' read -r folder allowed_dirs allowed_ext <<< "$rule"
  files=$(find "$folder" -name '*.h' -o -name '*.cc' | sort)
  [ "$folder" = pif ] && files=$(echo "$files" | grep -v '^pif/io/' || true)
  for f in $files; do
    while IFS=: read -r line inc; do
      # project include "a/b.h" -> a (or pif/io)
      dir=${inc%%/*}
      [[ "$inc" == pif/io/* ]] && dir=pif/io
      if [[ " $allowed_dirs " != *" $dir "* ]]; then
        echo "layering: $f:$line includes \"$inc\": $folder may include only: $allowed_dirs"
        bad=1
      fi
    done < <(grep -noE '^[[:space:]]*#[[:space:]]*include *"[^"]+"' "$f" | sed -E 's/[[:space:]]*#[[:space:]]*include *"([^"]+)"/\1/')
    while IFS=: read -r line inc; do
      for ext in $known_external; do
        [[ "$inc" == "$ext"* ]] || continue
        ok=0
        for a in $allowed_ext; do [[ "$inc" == "$a"* ]] && ok=1; done
        if [ "$ok" = 0 ]; then
          echo "layering: $f:$line includes <$inc>: $folder may use only: ${allowed_ext:-Eigen}"
          bad=1
        fi
      done
    done < <(grep -noE '^[[:space:]]*#[[:space:]]*include *<[^>]+>' "$f" | sed -E 's/[[:space:]]*#[[:space:]]*include *<([^>]+)>/\1/')
  done
done
# A folder's internal/ headers are not its interface: only the folder itself and its tests include
# them.
for dir in $(find . -path ./build -prune -o -type d -name internal -print | sed 's#^\./##'); do
  owner=${dir%/internal}
  while IFS=: read -r f line inc; do
    case "$f" in "$owner"/* | tests/"$owner"/*) continue ;; esac
    echo "layering: $f:$line includes \"$inc\": $dir is internal to $owner"
    bad=1
  done < <(git grep -nE "^[[:space:]]*#[[:space:]]*include *\"$dir/" -- '*.h' '*.cc' |
    sed -E 's/^([^:]+):([0-9]+):[[:space:]]*#[[:space:]]*include *"([^"]+)".*/\1:\2:\3/')
done
[ "$bad" = 0 ] && echo "layering: every library includes only its own layer and the ones below, and no folder's internal/ from outside"
exit "$bad"
