# Table 6 / Figure 6 (Section 7.9): full CDM and four ablations, 3 seeds each. The paper does not name
# the environment; its rewards (final 1193-1378, printed as positive costs) are of the size of
# Pendulum costs of barely trained policies (a uniform-random Pendulum episode returns -1215.1,
# docs/stability.md), and it trained "10 training episodes per trial": 2,000 env steps, inside the paper
# preset's 5,000 random warm-up steps, where every variant is the same random policy. This grid uses
# Pendulum and the paper's main protocol (500k env steps) at the paper scale instead.
#
# Paper scale: 5 variants x 3 seeds (the paper's first three) = 15 runs.
# Scale `cpu`: 15,000 env steps (the measured CDM budget on Pendulum in docs/results.md: final -147.7, -178.5,
# -187.7 for seeds 0-2), 15 runs; about 6.3 min per full-CDM run beside another run (25 s per
# 1,000 steps, table4_final.yaml), less for the fixed metric and the single model: about 85
# core-minutes, about 45 minutes with two runs at a time.
description: "Table 6 / Figure 6: ablations of CDM on Pendulum (metric regularisation, contraction, learned metric, ensemble)"
base:
  preset: paper
  steps: 500000
  env.name: pendulum
axes:
  seed: [42, 123, 456]
variants:
  full_cdm: {algo: cdm}
  no_metric_regularization: {algo: cdm, contraction.regularize_metric: false}
  no_contraction: {algo: cdm, stability.beta_stab_init: 0}
  fixed_metric: {algo: cdm, metric.fixed_identity: true}
  single_dynamics: {algo: cdm, model.members: 1}
scales:
  cpu:
    base: {preset: efficient, steps: 15000}
    axes:
      seed: [0, 1, 2]
