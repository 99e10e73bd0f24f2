# Close a sliding door by pushing it left (+y) or right (-y); robot data covers one direction,
# human data both, for the paper's generalization experiment.
name: drawer
direction: both
max_steps: 400
