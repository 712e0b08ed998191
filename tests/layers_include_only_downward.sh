#!/usr/bin/env bash
# The layers include only downward (docs/ARCHITECTURE.md):
#   contact <- core <- engine <- native_backend, box2d_backend <- sim <- analysis <- report, verify, cluster <- cli
# Every project include of every source file is checked against its folder's allowed prefixes;
# the backends and everything below them include no JSON, and sim names the concrete backends
# only in its factory (src/sim/backends.cpp). Usage: layers_include_only_downward.sh SOURCE_DIR
set -uo pipefail
cd "$1" || exit 1
below_sim="contact/ src/core/"
declare -A allowed=(
  [contact]="contact/"
  [src/core]="$below_sim"
  [engine]="$below_sim engine/"
  [native_backend]="$below_sim engine/ native_backend/"
  [box2d_backend]="$below_sim engine/ box2d_backend/"
  [src/sim]="$below_sim src/sim/"
  [src/analysis]="$below_sim src/sim/ src/analysis/"
  [src/report]="$below_sim src/sim/ src/analysis/ src/report/"
  [src/verify]="$below_sim src/sim/ src/analysis/ src/verify/"
  [src/cluster]="$below_sim src/sim/ src/analysis/ src/cluster/"
)
no_json="contact src/core engine native_backend box2d_backend"
bad=0
for dir in "${!allowed[@]}"; do
  for f in "$dir"/*.h "$dir"/*.cpp; do
    [[ -e $f ]] || continue
    while IFS= read -r inc; do
      [[ $inc == version.h ]] && continue
      [[ $f == src/sim/backends.cpp && ( $inc == native_backend/* || $inc == box2d_backend/* ) ]] && continue
      ok=0
      for p in ${allowed[$dir]}; do [[ $inc == "$p"* ]] && ok=1; done
      if ((!ok)); then echo "$f includes $inc: $dir may include only ${allowed[$dir]}"; bad=1; fi
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
    if [[ " $no_json " == *" $dir "* ]] && grep -q '^#include <nlohmann/' "$f"; then
      echo "$f includes nlohmann/json: the backends and the layers below them see plain structs"; bad=1
    fi
  done
done
# At most a handful of files directly in src/.
loose=$(find src -maxdepth 1 -type f | wc -l)
if ((loose > 4)); then echo "src/ holds $loose files directly; each belongs to a layer's folder"; bad=1; fi
((bad)) && exit 1
echo "ok: every include points down the layers"
