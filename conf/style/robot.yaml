# The robot demonstrator's execution: constant speed along straight segments, no noise (the
# schema's defaults, mtpi/sim/config.py DemoStyleConfig).
name: robot
