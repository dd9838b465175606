algo: sac
env:
  name: cartpole_continuous
steps: 5000
--set
sac.hidden_width=64
schedule.updates_per_step=5
env.max_episode_steps=100
