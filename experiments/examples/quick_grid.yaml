# A first sweep: CDM with and without its contraction term against SAC on Pendulum, two seeds,
# 5,000 env steps each (a few minutes with two workers). The `smoke` scale is the README tour's
# test (Readme.TheTourCommandsRun): one seed, 400 env steps.
description: "CDM with and without its contraction term against SAC, Pendulum, 5,000 env steps, 2 seeds"
base:
  env.name: pendulum
  steps: 5000
  eval.episodes: 5
axes:
  seed: [0, 1]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
  sac: {algo: sac}
scales:
  smoke:
    base: {steps: 400}
    axes: {seed: [0]}
