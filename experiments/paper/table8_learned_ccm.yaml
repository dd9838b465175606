# Table 8 (Section 7.12): learned CCM against CDM on Pendulum: final reward, convergence speed, resilience
# at model noise sigma = 0.1 (performance retained when trained with `model.noise: 0.1`, 10 % of each
# state dimension's standard deviation added to every simulated next state, Section 7.6's
# injection), and computation time (relative to MBPO in Table 7, so MBPO runs beside them).
# Retained = (R_noise - R_random) / (R_clean - R_random), R_random the random policy's
# mean return as `cdm report` measures it (20 uniform-random episodes from a fixed seed: -1281.7 on Pendulum).
#
# Paper scale: 5 variants x 5 seeds = 25 runs.
# Scale `cpu`: 15,000 env steps (the measured budget of both on Pendulum in docs/results.md), 3 seeds, 15 runs.
# Beside another run: CDM about 6.3 min, learned CCM about 7.5 min (414-467 s per 15,000 steps), MBPO
# about 24 min: 2 x 3 x 6.3 + 2 x 3 x 7.5 + 3 x 24 = 155 core-minutes, about 80 minutes with two runs
# at a time.
description: "Table 8: learned CCM vs CDM on Pendulum, clean and with model noise 0.1, with MBPO for the time ratio"
base:
  preset: paper
  steps: 500000
  env.name: pendulum
axes:
  seed: [42, 123, 456, 789, 1337]
variants:
  cdm: {algo: cdm}
  learned_ccm: {algo: learned_ccm}
  cdm_model_noise_0.1: {algo: cdm, model.noise: 0.1}
  learned_ccm_model_noise_0.1: {algo: learned_ccm, model.noise: 0.1}
  mbpo: {algo: mbpo}
scales:
  cpu:
    base: {preset: efficient, steps: 15000}
    axes:
      seed: [0, 1, 2]
