# Light intensity scaled by 0.5-1.5 per test scene, the light moved and tilted.
defaults:
  - none
light: 0.5
