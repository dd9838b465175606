# TD3's default preset: the published TD3 learner (sfujim/TD3 TD3.py and main.py: 2 × 256 ReLU,
# Adam 3e-4, batch 256, γ 0.99, τ 0.005, exploration noise 0.1, target noise 0.2 clipped at 0.5, policy delay 2,
# one update per env step) with SAC's classic-control collection: 1,000 random warm-up steps instead
# of 25,000 (so that a 15,000-step Pendulum run learns), an evaluation of 30 episodes every 250 env
# steps. 30, not 10: on Pendulum the 10-episode evaluation's standard error is ≈ 37 (std ≈ 117), and
# seed 2's final policy, which scores −140.6 over 50 episodes, drew −204.8 over 10 (docs/results.md).
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 1
  policy_updates: 0
eval:
  every: 1
  episodes: 30
