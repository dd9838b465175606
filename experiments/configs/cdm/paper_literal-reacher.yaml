# Reacher episodes are 50 steps: 10 episodes per iteration.
schedule:
  iteration_steps: 500
