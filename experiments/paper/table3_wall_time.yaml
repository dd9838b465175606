# Tables 3 and 9 (Sections 6.2, 7.13): wall-clock time of SAC, MBPO and CDM for 500k env steps on the
# five environments, each at its paper preset (the paper's protocol for CDM and SAC, the published
# MBPO schedule). One seed. Time only compares between runs of one machine and one load: run the
# grid with nothing else on the machine.
#
# Paper scale: 3 x 5 = 15 runs of 500k steps.
# Scale `cpu`: CDM and SAC keep the full 500k steps: the paper presets make few updates per env step
# (50 policy updates per iteration of 10 episodes), and CDM's 500k Pendulum steps took 567 s on one
# core (docs/results.md). MBPO's published schedule costs about 0.2-0.55 s of CPU per env step (20-40 SAC
# updates per step, 100,000 rollouts and a refit every 250 steps), about 28-76 hours per 500k, so it
# runs its 5,000 warm-up steps and 4 iterations (6,000 steps); its cost per env step is the wall_s
# difference between its 5,000- and 6,000-step metrics rows (it grows with the data, so x 495 is a
# lower bound for 500k). Estimated minutes, one run beside another:
#   cdm   Pendulum 12, CartPole 12, Reacher 50 (1,000 iterations of 500 steps), HalfCheetah 5, Walker2d 6
#   sac   about 3, 3, 10, 2, 3
#   mbpo  about 5, 5, 6, 13 (BM_MbpoIteration/half_cheetah: 190 s per 250 steps), 8
# = about 145 core-minutes, 75 minutes with two runs at a time (Reacher's CDM run is the longest, ~50 min).
# Measured on 2026-12-22 (AMD EPYC Zen 5, two runs at a time): SAC's 500k steps take about 28 min on
# Pendulum and CartPole, not 3, one update per env step at about 3.3 ms. A SAC step costs the same
# all through a run (one update of a fixed batch, evaluations at a fixed cadence), so on the three
# MuJoCo environments SAC runs 50,000 steps and `cdm report --wall-time-at 500000` extrapolates it
# at its last rows' rate; its full Pendulum and CartPole runs check that extrapolation
# (experiments/paper/README.md).
description: "Tables 3/9: wall time of SAC, MBPO and CDM per 500k env steps at the paper presets"
base:
  preset: paper
  steps: 500000
axes:
  env.name: [pendulum, cartpole_continuous, reacher, half_cheetah, walker2d]
  seed: [42]
variants:
  sac: {algo: sac}
  mbpo: {algo: mbpo}
  cdm: {algo: cdm}
scales:
  cpu:
    axes:
      seed: [0]
    when:
      - match: {algo: mbpo}
        set: {steps: 6000}
      - match: {algo: sac, env.name: reacher}
        set: {steps: 50000}
      - match: {algo: sac, env.name: half_cheetah}
        set: {steps: 50000}
      - match: {algo: sac, env.name: walker2d}
        set: {steps: 50000}
