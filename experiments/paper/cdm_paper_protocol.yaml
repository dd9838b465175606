# CDM at the paper's own protocol and budget: the `paper` presets (Appendix C.2: 5,000 warm-up steps,
# 10 episodes per iteration, 50 ensemble / 25 metric / 50 policy updates per iteration), 500k env
# steps, the paper's five seeds, with and without the contraction term. It tests Table 4's CDM
# numbers (HalfCheetah 5890 ± 210, Walker2d 4680 ± 230, ...) against the protocol the paper states.
#
# No cpu scale: the paper presets make so few updates that the paper scale fits a two-core machine.
# Measured in the Table 3 grid (2026-12-22, AMD EPYC Zen 5, two runs at a time): 500k steps of CDM
# take 104 s (HalfCheetah), 126 s (Walker2d), 241 s (Pendulum), 223 s (CartPole), 1,035 s (Reacher),
# so the 50 runs take about 4.8 hours of one core. The MuJoCo tasks come first.
description: "CDM and CDM without the term at the paper's protocol (paper presets), 500k env steps, the paper's 5 seeds"
base:
  preset: paper
  steps: 500000
axes:
  env.name: [half_cheetah, walker2d, pendulum, cartpole_continuous, reacher]
  seed: [42, 123, 456, 789, 1337]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
