# ACT (Zhao et al.): per-camera feature-map tokens (two views + wrist) and proprioception, a
# transformer encoder-decoder predicting a chunk of end-effector actions, trained as a CVAE.
# Paper sizes here (GPU); experiment=quickstart_act is the CPU preset. Robot demos only.
defaults:
  - override /retarget@_global_.retarget: "off"
  - override /backbone@_global_.backbone: null  # ACT's transformer is its own
_target_: mtpi.policies.act.ACTPolicy
cameras: [cam_left, cam_right, cam_wrist]
chunk_size: ${data.horizon}  # 16 frames = 1.6 s (the paper: 100 steps at 50 Hz = 2 s)
n_action_steps: 8
image_size: ${data.image_size}
d_model: 512
n_heads: 8
dim_feedforward: 3200
n_encoder_layers: 4
n_decoder_layers: 1
n_vae_layers: 4
latent_dim: 32
kl_weight: 10.0
dropout: 0.1
attention_dropout: null  # null: dropout (the paper's ACT); 0: no dropout on attention weights
temporal_ensemble_coeff: null  # 0.01: query every frame and average the chunks (the paper's)
encoder:
  _partial_: true
