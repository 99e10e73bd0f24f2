# Grasp a cube and lift it 10 cm.
name: lift
max_steps: 300
