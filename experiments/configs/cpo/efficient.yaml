# CPO's default preset: the trust region of the CPO paper and OmniSafe (PKU-Alignment/omnisafe
# omnisafe/configs/on-policy/CPO.yaml: target_kl 0.01, cg_damping 0.1, 2 × 64 tanh, critics by
# Adam 1e-3 in 10 passes of minibatches of 128, γ = γ_C = 0.99, λ = λ_C = 0.95), 2,048 steps per
# update (OmniSafe's 1e6-step benchmark, benchmarks/on-policy/README.md), conjugate gradients of
# 10 iterations (Achiam et al. 2017), the rollout collected from 8 environments at once,
# observation and reward normalisation as for PPO, an evaluation every 5 rollouts.
env:
  cost: true
schedule:
  rollout_steps: 2048
  num_envs: 8
cpo:
  value_minibatches: 16
eval:
  every: 5
  episodes: 10
