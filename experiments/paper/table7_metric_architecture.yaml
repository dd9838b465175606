# Table 7 (Section 7.11): metric network architecture on Pendulum, 1 x 64, 2 x 128 (the default),
# 3 x 128 and 2 x 256 hidden units, reward and training time; the paper gives the times relative to
# MBPO, so MBPO runs beside them.
#
# Paper scale: 5 variants x 5 seeds = 25 runs.
# Scale `cpu`: 15,000 env steps (the CDM Pendulum budget of docs/results.md), 3 seeds, 15 runs. Beside another
# run: CDM about 6.3 min (2 x 256 and 3 x 128 up to ~15 % more: 25 metric updates per 250 steps,
# 13 ms each at 2 x 128), MBPO about 24 min (45 s per 1,000 steps + refits growing with the data,
# table4_final.yaml): 4 x 3 x 7 + 3 x 24 = 156 core-minutes, about 80 minutes with two runs at a time.
# Training times are comparable only between runs of one machine and one load.
description: "Table 7: metric network architecture (layers x width) on Pendulum, with MBPO for the time ratio"
base:
  preset: paper
  steps: 500000
  env.name: pendulum
axes:
  seed: [42, 123, 456, 789, 1337]
variants:
  metric_1x64: {algo: cdm, metric.layers: 1, metric.hidden: 64}
  metric_2x128: {algo: cdm, metric.layers: 2, metric.hidden: 128}
  metric_3x128: {algo: cdm, metric.layers: 3, metric.hidden: 128}
  metric_2x256: {algo: cdm, metric.layers: 2, metric.hidden: 256}
  mbpo: {algo: mbpo}
scales:
  cpu:
    base: {preset: efficient, steps: 15000}
    axes:
      seed: [0, 1, 2]
