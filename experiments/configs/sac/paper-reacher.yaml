# Reacher episodes are 50 steps: an evaluation every 10 episodes (500 env steps).
schedule:
  iteration_steps: 500
