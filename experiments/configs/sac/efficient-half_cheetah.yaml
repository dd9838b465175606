# HalfCheetah: the published 5,000 random start steps for MuJoCo (BASELINES.md), an evaluation of 10
# episodes every 5,000 env steps.
schedule:
  warmup_steps: 5000
  iteration_steps: 5000
