# Object colours shifted by up to 0.25 per RGB channel per test scene; table and floor tinted.
defaults:
  - none
appearance: 0.25
