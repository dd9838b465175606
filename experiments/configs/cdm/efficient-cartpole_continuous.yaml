# CartPole: five SAC updates per env step, half of each SAC batch from real transitions,
# faster-moving target critics and mbrl-lib's MBPO CartPole target entropy −0.05 (instead of
# −dim(u) = −1; see the MBPO file). With the default 10 % real data the policy learnt to balance but
# drifted to the end of the track (5,000 steps: best evaluation 196.7, final 192.4). With one SAC
# update per env step (and the rest of this file) seeds 0-4 reached best 200.0, 196.6, 200.0,
# 199.7, 197.4: still climbing at 5,000 steps. All real data instead of half (`schedule.real_ratio
# = 1`) reached 200 for four of seeds 0-4 but ended at 148-200. Measured (docs/results.md): with this file
# seeds 0-4 reach 200 and end at 200 on both of OpenBLAS's Haswell and SkylakeX kernels.
schedule:
  updates_per_step: 5
  real_ratio: 0.5
sac:
  tau: 0.01
  target_entropy_auto: false
  target_entropy: -0.05
