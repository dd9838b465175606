# Table 5 / Figure 2: env steps to reach 90 % of the best baseline's performance. The best baseline
# of Table 4 is SAC on every environment (second to CDM everywhere), so this grid is CDM and SAC:
# the subset of table4_final.yaml that Table 5 needs, with the same settings at both scales. The
# Table 4 sweep holds these runs; `cdm report` on it gives the same learning curves.
#
# Paper scale: 2 x 5 x 5 = 50 runs, evaluations every iteration of the paper preset (2,000 env steps
# on Pendulum and CartPole, 500 on Reacher, 10,000 on HalfCheetah and Walker2d).
# Scale `cpu`: 2 x 5 x 3 = 30 runs at table4_final.yaml's budgets, an evaluation every 250 env steps
# (HalfCheetah SAC: every 1,000). Minutes per run (table4_final.yaml's arithmetic): cdm 4.2 / 5.0 /
# 2.3 / 2.5 / 2.8, sac 2.5 / 0.8 / 1.0 / 1.2 / 1.5 (Pendulum / CartPole / Reacher / HalfCheetah /
# Walker2d) = 23.8 per seed, 71 core-minutes: about 36 minutes with two runs at a time. The paper's
# step counts (110k-380k) lie far beyond these budgets; within them the report can only give the
# steps at which each run first reaches a threshold.
description: "Table 5 / Figure 2: steps to 90 % of the best baseline (CDM vs SAC, the best baseline of Table 4)"
base:
  preset: paper
  steps: 500000
axes:
  env.name: [pendulum, cartpole_continuous, reacher, half_cheetah, walker2d]
  seed: [42, 123, 456, 789, 1337]
variants:
  cdm: {algo: cdm}
  sac: {algo: sac}
scales:
  cpu:
    base: {preset: efficient}
    axes:
      seed: [0, 1, 2]
    when:
      - match: {env.name: pendulum}
        set: {steps: 10000}
      - match: {env.name: cartpole_continuous}
        set: {steps: 5000}
      - match: {env.name: reacher}
        set: {steps: 5000}
      - match: {env.name: half_cheetah}
        set: {steps: 5000}
      - match: {env.name: walker2d}
        set: {steps: 5000}
      # As in table4_final.yaml: CDM's 1,000 warm-up steps, an evaluation every 1,000 env steps.
      - match: {env.name: half_cheetah, algo: sac}
        set: {schedule.warmup_steps: 1000, schedule.iteration_steps: 1000}
