# Floating human hand; keypoints through an emulated hand tracker; grasp from the image heuristic.
defaults:
  - /style@style: natural  # style=matched: the robot demonstrator's execution
  - _self_

name: human
hand_anchor: ${.style.hand_anchor}  # the style's (natural: the paper's wrist; matched: the palm,
# where the robot's anchor sits, docs/demonstrators.md); set it to override the style's
tracker:
  noise_px: 0.8
  jitter_px: 1.0
  jitter_corr: 0.85
  drop_prob: 0.02
  drop_len: 3
grasp_label:
  radius_px: 6.0
  consecutive: 3
  prehensile_only: true  # grasp labels in tasks that grasp only (the paper's); the drawer's are 0
