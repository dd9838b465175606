# CPO as in OmniSafe's reference configuration (configs/on-policy/CPO.yaml): 2 environments × 1,024
# steps per update, 15 conjugate-gradient iterations, a budget of 25 per episode (Safety-Gymnasium's
# velocity tasks), critics in 10 passes of minibatches of 128.
env:
  cost: true
schedule:
  rollout_steps: 2048
  num_envs: 2
cpo:
  cg_iters: 15
  cost_limit: 25
  value_minibatches: 16
eval:
  every: 5
  episodes: 10
