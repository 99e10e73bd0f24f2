#!/bin/bash
# training throughput: one process on 2 threads vs two 1-thread processes side by side
cd "$(git rev-parse --show-toplevel)"; export MUJOCO_GL=egl; LOGS=${LOGS:-/tmp}
B=".venv/bin/python -m mtpi.bench.train --steps 40 --rounds 2 task=serve"
for spec in "quickstart" "quickstart_dp" "quickstart_act" "quickstart_act policy.attention_dropout=0"; do
  name=$(echo $spec | tr ' =.' '___')
  echo "== $spec: one process, 2 threads"
  env -u OMP_NUM_THREADS -u MTPI_CORES $B experiment=$spec 2>&1 | grep -E "^(bench|  round|bare)"
  echo "== $spec: two processes side by side, 1 thread each"
  for i in 1 2; do OMP_NUM_THREADS=1 MTPI_CORES=1 $B experiment=$spec > $LOGS/${name}_$i.log 2>&1 & done; wait
  for i in 1 2; do echo "  process $i:"; grep -E "^(bench|  round|bare)" $LOGS/${name}_$i.log; done
done
