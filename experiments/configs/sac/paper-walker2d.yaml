# 1000-step episodes: an evaluation every 10 episodes (10,000 env steps).
schedule:
  iteration_steps: 10000
