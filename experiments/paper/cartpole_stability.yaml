# Stability of learning itself on CartPole (continuous), where every method reaches the maximum of
# 200 within 5,000 env steps (docs/results.md, Table 4 at cpu scale): runs continued to 20,000 env steps,
# 5 seeds, CDM, CDM without its contraction term and MBPO, their `efficient` presets (with their
# CartPole files). Measured by `cdm report`: the fraction of evaluations after a run first reaches
# 200 that stay at or above 195, and the deepest drop after it. One such collapse was seen before:
# `cdm train --env cartpole_continuous --algo cdm --steps 8000 --seed 4` reached 200 at 3,500 env
# steps, held it through 6,750, fell to 63.8 at 7,000 and ended at 119.0 at 8,000.
#
# Each preset evaluates 10 episodes every 250 env steps (one iteration). One scale: `--scale cpu`
# is the top level (results under experiments/results/cartpole_stability-cpu/).
description: "CartPole to 20,000 env steps: does the contraction term prevent or cause collapses? CDM, CDM without contraction, MBPO, 5 seeds"
base:
  preset: efficient
  steps: 20000
  env.name: cartpole_continuous
axes:
  seed: [0, 1, 2, 3, 4]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
  mbpo: {algo: mbpo}
scales:
  cpu: {}
