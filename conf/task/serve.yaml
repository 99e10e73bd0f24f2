# Pick up an item and put it on a plate whose position varies (the paper's Serve Egg / Fork on Plate).
name: serve
max_steps: 400
