# Budgets where published learning curves separate the methods: HalfCheetah at 100,000 env steps
# (TD3's published curve, sfujim/TD3 learning_curves, 10 seeds: 3,352 ± 851 at 50k, 5,514 ± 554 at
# 100k) and Reacher at 30,000 (−4.8 at 20k), CDM, CDM without its contraction term, CDM as the paper
# writes it, MBPO, SAC and TD3, 5 seeds, each algorithm's `efficient` preset. Walker2d is left to the
# paper-scale grid (table4_final.yaml): TD3's published curve there is 770 ± 586 at 100k, 1,409 ± 966
# at 150k and 2,421 ± 872 at 200k (the same learning_curves, 10 seeds), still far from its
# asymptote and with a spread that hides the methods' differences below 150,000-200,000 env steps.
#
# Every run of one seed evaluates from the same start states (the run's evaluation seed), so the
# methods are compared seed by seed (paired). Evaluations: 10 episodes every 5,000 env steps on
# HalfCheetah and every 1,000 on Reacher, for every algorithm (each preset's own cadence would
# evaluate CDM every 250 env steps: 10,000 evaluation steps per 250 training steps on HalfCheetah).
#
# The grid has one scale: `--scale cpu` is the top level (results under
# experiments/results/mujoco_budgets-cpu/). Its time is in docs/experiments.md.
description: "HalfCheetah 100k and Reacher 30k: CDM, CDM without contraction, CDM as written, MBPO, SAC, TD3, 5 seeds"
base:
  preset: efficient
  eval.episodes: 10
# Seed first: every environment and method runs once before any second seed.
axes:
  seed: [0, 1, 2, 3, 4]
  env.name: [reacher, half_cheetah]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
  # The paper's method as written (the literal keys of cdm/paper_literal.yaml on this grid's preset):
  # Eq. 16's difference-form hinge, open-loop finite-difference displacements, no metric upper bound,
  # the policy term on every update over the whole batch, rollouts through the combined model.
  cdm_literal: {algo: cdm, contraction.loss_form: difference, displacement.method: finite_difference,
                displacement.loop: open, metric.max_eigenvalue: 0, schedule.stability_every: 1,
                schedule.stability_batch: 256, model.sampling: weighted_mean}
  mbpo: {algo: mbpo}
  sac: {algo: sac}
  td3: {algo: td3}
when:
  - match: {env.name: reacher}
    set: {steps: 30000}
  - match: {env.name: half_cheetah}
    set: {steps: 100000}
  # Evaluation cadence in iterations: CDM and the Reacher runs of the off-policy presets iterate
  # every 250 env steps; MBPO's HalfCheetah preset every 1,000; SAC's and TD3's HalfCheetah
  # presets every 5,000.
  - match: {env.name: reacher}
    set: {eval.every: 4}
  - match: {env.name: half_cheetah, algo: cdm}
    set: {eval.every: 20}
  - match: {env.name: half_cheetah, algo: mbpo}
    set: {eval.every: 5}
  - match: {env.name: half_cheetah, algo: sac}
    set: {eval.every: 1}
  - match: {env.name: half_cheetah, algo: td3}
    set: {eval.every: 1}
scales:
  cpu: {}
