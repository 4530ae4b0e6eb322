#!/bin/bash
# The drape benchmark on the GPU machine (the second call after bench/device/kit.sh's first):
#
#   bash bench/device/run.sh "STEP ARG..." ["STEP ARG..." ...]
#
# Installs Warp, newton and shapely into /tmp/site ($SITE) once per machine and unpacks the corpus and the
# bodies beside the repo, then runs each quoted step in turn:
#   "cases TAG FILE [drape_gpu.py options]"  drape the cases FILE lists (one per line), 16 slots
#                                            (for at most $SECS seconds where SECS is set)
#   "more SECONDS TAG [options]"             drape the cases not yet draped, in spread order, for
#                                            at most SECONDS: cases with a row in any rows file of
#                                            this machine, in .device/w2/rows-*.jsonl (carried) or
#                                            in the files $EXCLUDE names (a glob in the repo) are left out
#   "det CASE [options]"                     drape CASE alone twice, each in a fresh process, and
#                                            print how far apart the two meshes end
#   "trace TAG FILE [drape_trace.py options]"  bench/drape_trace.py on each case FILE lists, side by
#                                            side (one process each), into $OUT/trace-TAG.txt
#                                            (each for at most $SECS seconds where SECS is set)
#   "objs TAG"                               pack the draped meshes (drape.obj) of run TAG's failed
#                                            cases and of those with cloth on the floor into
#                                            $OUT/objs-TAG.tar.xz, to be looked at (pictures) here
#   "kcache"                                 pack Warp's kernel cache into $OUT/kcache.tar.xz
#                                            (when under 15 MB): carried back in .device/w3/, a fresh
#                                            machine loads it and skips the first compilation (~90 s)
# Each step's log and rows come back under $OUT (TAG.log, rows-TAG.jsonl; at most 8 files come back).
set -u
export PYTHONUNBUFFERED=1
repo=$(pwd)
kit=$repo/.device/w2
site=${SITE:-/tmp/site}
common=(--device "${DEVICE:-cuda}" --bodies /tmp/bodies --set timeout_s=400 --mesh-workers 8)

install_site() {
  if [ -f "$site"/.ok ]; then return; fi
  mkdir -p "$site"
  cat /tmp/parts/warp.part00 "$kit/warp.part01" > /tmp/warp.tar.xz
  echo "$(cat "$kit/warp.sha")  /tmp/warp.tar.xz" | sha256sum -c --quiet - || { echo "call 1 missing: start again"; exit 3; }
  xz -d -T8 < /tmp/warp.tar.xz | tar -x -C "$site" || return 1
  xz -d -c "$kit/warp-clang.so.xz" > "$site"/warp/bin/warp-clang.so || return 1
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target "$site" \
    /tmp/parts/*.whl "$kit"/*.whl || return 1
  touch "$site"/.ok
}

unpack_shared() {
  mkdir -p /tmp/bodies && tar -xJf "$kit/shared.tar.xz" -C "$repo/.." && cp "$repo/../shared/bodies/"*.obj /tmp/bodies/
}

excluded() {
  local f
  for f in /tmp/runs/*/rows.jsonl "$kit"/rows-*.jsonl ${EXCLUDE:+$repo/$EXCLUDE}; do
    [ -s "$f" ] && printf -- '--exclude-rows\n%s\n' "$f"
  done
}

step_cases() {
  local tag=$1 file=$2; shift 2
  local args=() c
  for c in $(cat "$file"); do args+=(--cases "$c"); done
  # at most $SECS seconds (default: no limit); the rows of the cases that ended come back either way
  timeout "${SECS:-0}" python3 bench/drape_gpu.py "${common[@]}" --batch 16 "${args[@]}" "$@" --out "/tmp/runs/$tag" \
    > "$OUT/$tag.log" 2>&1
  cp "/tmp/runs/$tag/rows.jsonl" "$OUT/rows-$tag.jsonl"
  tail -16 "$OUT/$tag.log"
}

step_more() {
  local secs=$1 tag=$2; shift 2
  local skip
  mapfile -t skip < <(excluded)
  # said at once, so that a run that leaves out fewer cases than meant (EXCLUDE forgotten) can be
  # stopped before it re-drapes cases already measured
  echo "more $tag: leaving out the cases of $(( ${#skip[@]} / 2 )) rows files: ${skip[*]//--exclude-rows/}"
  mkdir -p "/tmp/runs/$tag"
  timeout "$secs" python3 bench/drape_gpu.py "${common[@]}" --batch 16 --spread "${skip[@]}" "$@" \
    --out "/tmp/runs/$tag" > "$OUT/$tag.log" 2>&1
  cp "/tmp/runs/$tag/rows.jsonl" "$OUT/rows-$tag.jsonl"
  tail -2 "$OUT/$tag.log"
}

step_det() {
  local case=$1 k; shift
  for k in 1 2; do
    python3 bench/drape_gpu.py "${common[@]}" --cases "$case" "$@" --out "/tmp/det$k" | tail -1
  done
  python3 - "/tmp/det1/cases/$case/drape.obj" "/tmp/det2/cases/$case/drape.obj" <<'PY'
import sys
import numpy as np
def obj_vertices(path):
    with open(path) as lines:
        return np.array([[float(x) for x in line.split()[1:4]] for line in lines if line.startswith("v ")])
a, b = (obj_vertices(p) for p in sys.argv[1:3])
d = np.linalg.norm(a - b, axis=1) if a.shape == b.shape else None
print("det: vertices", len(a), "max distance", None if d is None else f"{d.max():.5f}",
      "median", None if d is None else f"{np.median(d):.6f}", "(units of the OBJ)")
PY
}

step_trace() {
  local tag=$1 file=$2 c; shift 2
  mkdir -p "/tmp/trace-$tag"
  for c in $(cat "$file"); do
    # capped as the cases steps are: uncapped traces can hold the call to its 600 s limit
    timeout "${SECS:-0}" python3 bench/drape_trace.py "$c" --device "${DEVICE:-cuda}" --bodies /tmp/bodies "$@" \
      > "/tmp/trace-$tag/${c//\//_}.txt" 2>&1 &
  done
  wait
  for c in $(cat "$file"); do cat "/tmp/trace-$tag/${c//\//_}.txt"; echo; done > "$OUT/trace-$tag.txt"
  grep -h '^{' "/tmp/trace-$tag/"*.txt
}

step_objs() {
  local tag=$1 run=/tmp/runs/$1
  python3 - "$run/rows.jsonl" > "/tmp/objs-$tag.txt" <<'PY'
import json, sys
for line in open(sys.argv[1]):
    row = json.loads(line)
    if not row.get("success") or row.get("measures", {}).get("on_floor_fraction", 0) > 0:
        print(f"cases/{row['case']}/drape.obj")
PY
  tar -C "$run" -cf - -T "/tmp/objs-$tag.txt" | xz -T8 -6 > "$OUT/objs-$tag.tar.xz"
  echo "objs $tag: $(wc -l < "/tmp/objs-$tag.txt") meshes, $(stat -c %s "$OUT/objs-$tag.tar.xz") bytes"
}

step_kcache() {
  tar -C "$HOME/.cache" -cf - warp | xz -T8 -6 > "$OUT/kcache.tar.xz"
  local size
  size=$(stat -c %s "$OUT/kcache.tar.xz")
  echo "kernel cache: $(du -sh "$HOME/.cache/warp" | cut -f1) unpacked, $size bytes as xz"
  [ "$size" -lt 15000000 ] || { rm -f "$OUT/kcache.tar.xz"; echo "kernel cache too large to come back"; }
}

load_kcache() {
  local pack
  for pack in "$repo/.device/w3/kcache.tar.xz" "$kit/kcache.tar.xz"; do
    if [ -f "$pack" ] && [ ! -f "$HOME/.cache/.kcache-loaded" ]; then
      mkdir -p "$HOME/.cache" && xz -d -c "$pack" | tar -x -C "$HOME/.cache" && touch "$HOME/.cache/.kcache-loaded"
      echo "kernel cache loaded from $pack"
    fi
  done
}

nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
t0=$(date +%s)
install_site && unpack_shared || exit 3
load_kcache
export PYTHONPATH="$site"
echo "ready after $(( $(date +%s) - t0 )) s"
(nvidia-smi dmon -s u -d 5 > "$OUT/dmon.txt" 2>&1 &)
# a step written "&STEP ..." runs in the background beside the next ones (variants of a few cases
# share the GPU); the step "wait" waits for all of those
for spec in "$@"; do
  read -r -a words <<< "$spec"
  name=${words[0]#&}
  case $name in
    cases|more|det|kcache|objs|trace)
      if [ "$name" != "${words[0]}" ]; then
        ( "step_$name" "${words[@]:1}" > "/tmp/bg-$$-${words[1]}.txt"; echo "== $name ${words[1]} done at $(( $(date +%s) - t0 )) s" >> "/tmp/bg-$$-${words[1]}.txt" ) &
        continue
      fi
      "step_$name" "${words[@]:1}" ;;
    wait) wait; cat /tmp/bg-$$-*.txt 2>/dev/null; rm -f /tmp/bg-$$-*.txt ;;
    *) echo "unknown step: ${words[0]}"; exit 2 ;;
  esac
  echo "== ${words[0]} done at $(( $(date +%s) - t0 )) s"
done
wait
cat /tmp/bg-$$-*.txt 2>/dev/null
# at most 8 files come back from the machine: logs, rows and traces go into one pack when more
files=$(find "$OUT" -maxdepth 1 -type f \( -name '*.log' -o -name '*.jsonl' -o -name '*.txt' \) | wc -l)
if [ "$files" -gt 5 ]; then
  (cd "$OUT" && shopt -s nullglob && packed=(*.log *.jsonl *.txt) \
    && tar -cJf results.tar.xz -- "${packed[@]}" && rm -f -- "${packed[@]}")
  echo "logs, rows and traces packed into results.tar.xz"
fi
