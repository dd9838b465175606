# 1000-step episodes: 10 episodes per iteration.
schedule:
  iteration_steps: 10000
