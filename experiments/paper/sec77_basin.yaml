# Section 7.7: basin of attraction. This grid trains; afterwards `cdm certify --run DIR` on each run
# directory measures the basin on the true environment (the fraction of 1,000 start states from the
# reset distribution, its width x1 and x2, whose episode ends in the goal set and stays there) with
# the one-step condition, the decay and Theorem 2's quantities (docs/stability.md).
# HalfCheetah has no equilibrium and no goal set, so it is left out. SAC (certified under M = I) and
# learned CCM (under M = W^-1) are the references, as in the certificate table of docs/stability.md.
#
# Paper scale: 3 algorithms x 4 environments x 5 seeds = 60 runs.
# Scale `cpu`: Pendulum 15,000 env steps, CartPole 5,000 (the measured budgets of docs/results.md), Reacher and
# Walker2d 10,000; 3 seeds, 36 runs. Minutes per run beside another run (table4_final.yaml's rates):
#   cdm          6.3 / 5.0 / 4.7 / 5.5     (Pendulum / CartPole / Reacher / Walker2d)
#   learned_ccm  7.5 / 2.5 / 9.2 / 13.0
#   sac          3.8 / 0.8 / 2.0 / 3.0
# = 63 per seed, 190 core-minutes: about 95 minutes with two runs at a time, then `cdm certify`
# (a few minutes per run). Measured on 2026-12-24 (AMD EPYC Zen 5): 37 minutes with two runs at a time,
# then 2-185 s of `cdm certify` per run (docs/results.md, Section 7.7).
description: "Section 7.7: training runs whose basin of attraction `cdm certify` measures (CDM, learned CCM, SAC)"
base:
  preset: paper
  steps: 500000
axes:
  env.name: [pendulum, cartpole_continuous, reacher, walker2d]
  seed: [42, 123, 456, 789, 1337]
variants:
  cdm: {algo: cdm}
  learned_ccm: {algo: learned_ccm}
  sac: {algo: sac}
scales:
  cpu:
    base: {preset: efficient}
    axes:
      seed: [0, 1, 2]
    when:
      - match: {env.name: pendulum}
        set: {steps: 15000}
      - match: {env.name: cartpole_continuous}
        set: {steps: 5000}
      - match: {env.name: reacher}
        set: {steps: 10000}
      - match: {env.name: walker2d}
        set: {steps: 10000}
