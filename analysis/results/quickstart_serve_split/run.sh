#!/bin/bash
# MT-π quickstart on serve, 2 training seeds side by side (a core each): 50 test + 50 dev scenes each
cd "$(git rev-parse --show-toplevel)"; export MUJOCO_GL=egl
S=multirun/quickstart_serve_split
.venv/bin/python -m mtpi.run -m experiment=quickstart task=serve seed=0,1 evaluate.num_episodes=50 \
  evaluate.split=test progress=false hydra/launcher=joblib hydra.launcher.n_jobs=2 hydra.sweep.dir=$S/test
CK=$(ls $S/test/*/train/checkpoints/last.safetensors | paste -sd,)
.venv/bin/python -m mtpi.eval -m "checkpoint=$CK" task=serve split=dev num_episodes=50 workers=2 \
  progress=false hydra/launcher=joblib hydra.launcher.n_jobs=2 hydra.sweep.dir=$S/dev
echo finished
