# ACT (Zhao et al.): per-camera feature-map tokens (two views + wrist) and proprioception, a
# transformer encoder-decoder predicting a chunk of end-effector actions, trained as a CVAE.
# Paper sizes (GPU): every setting and its default is ACTConfig's (mtpi/policies/act/config.py);
# here only what differs. experiment=quickstart_act is the CPU preset. Robot demos only.
defaults:
  - /policy_schema@_here_: act
  - override /retarget@_global_.retarget: "off"
  - override /backbone@_global_.backbone: null  # ACT's transformer is its own
  - _self_
_target_: mtpi.policies.act.ACTPolicy
chunk_size: ${data.horizon}  # 16 frames = 1.6 s (the paper: 100 steps at 50 Hz = 2 s)
image_size: ${data.image_size}
encoder:
  _partial_: true
