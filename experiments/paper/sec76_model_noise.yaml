# Section 7.6: resilience to model errors. The paper injects f_noisy = f_theta + eta,
# eta ~ N(0, sigma_noise^2 I), and reports the performance kept "under 10 % model noise" (CDM 78 %,
# MBPO 52 %) without saying 10 % of what. `model.noise = s` adds N(0, (s * std_i)^2) to dimension i of
# every next state the model simulates (model rollouts, planning), std_i being that dimension's standard
# deviation in the replay buffer: s = 0.1 is 10 % of each dimension's spread. Noise 0 is the clean
# reference. The paper does not name the environment; Table 8's resilience column (78 %) is Pendulum's.
# Retained = (R_noise - R_random) / (R_clean - R_random), R_random the random policy's
# mean return as `cdm report` measures it (20 uniform-random episodes from a fixed seed: -1281.7 on Pendulum).
#
# Paper scale: 2 algorithms x 4 noise levels x 5 seeds = 40 runs.
# Scale `cpu`: 10,000 env steps (MBPO's measured Pendulum budget; 15,000 would make the grid about
# 3 hours), 3 seeds, 24 runs. Beside another run: CDM about 4.2 min, MBPO about 13.3 min
# (757-835 s per 10,000 steps): 12 x 4.2 + 12 x 13.3 = 210 core-minutes, about 105 minutes with two
# runs at a time.
description: "Section 7.6: model noise sigma in {0, 0.05, 0.1, 0.2} (fraction of each state dimension's std), CDM vs MBPO on Pendulum"
base:
  preset: paper
  steps: 500000
  env.name: pendulum
axes:
  model.noise: [0, 0.05, 0.1, 0.2]
  seed: [42, 123, 456, 789, 1337]
variants:
  cdm: {algo: cdm}
  mbpo: {algo: mbpo}
scales:
  cpu:
    base: {preset: efficient, steps: 10000}
    axes:
      seed: [0, 1, 2]
