# HalfCheetah: the published 25,000 random start steps (sfujim/TD3 for MuJoCo), an evaluation every
# 5,000 env steps of 10 episodes.
schedule:
  warmup_steps: 25000
  iteration_steps: 5000
