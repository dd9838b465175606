# HalfCheetah: the published 5,000 random start steps for MuJoCo (softlearning's
# n_initial_exploration_steps, as in jannerm/mbpo examples/development/variants.py), an evaluation of 10
# episodes every 5,000 env steps.
schedule:
  warmup_steps: 5000
  iteration_steps: 5000
