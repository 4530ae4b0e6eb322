#!/bin/bash
# Drape the corpus in parallel shards on one GPU (throughput for the SSR), then merge.
#   bash bench/gpu_shards.sh SECONDS "NAME:N:drape_gpu.py options" ["NAME2:N2:options" ...]
# Each group NAME runs N interleaved shards of the cases its options select; all groups run at once.
# Results: $OUT/NAME/rows.jsonl and $OUT/NAME/summary.json (the files-back limit allows few files).
budget=$1; shift
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
for group in "$@"; do
  IFS=: read -r name n opts <<< "$group"
  for i in $(seq 0 $((n - 1))); do
    timeout "$budget" python3 bench/drape_gpu.py --device cuda --out "/tmp/$name/s$i" --case-dir "/tmp/cases/$name" \
      --shard "$i/$n" $opts > "/tmp/$name.s$i.log" 2>&1 &
    sleep 2
  done
done
wait
for group in "$@"; do
  IFS=: read -r name n opts <<< "$group"
  echo "== $name ($n shards: $opts)"; tail -2 "/tmp/$name.s0.log"
  python3 bench/drape_merge.py "$OUT/$name" /tmp/$name/s*/rows.jsonl
done
