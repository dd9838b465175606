# CartPole: half of each SAC batch from real transitions, faster-moving target critics and
# mbrl-lib's MBPO CartPole target entropy −0.05 (instead of −dim(u) = −1; see the MBPO file). With
# the default 10 % real data the policy learnt to balance but drifted to the end of the track
# (5,000 steps: best evaluation 196.7, final 192.4); two SAC updates per env step made it worse
# (best 200 early, final 102.7), with or without the stability term. Measured (README): with this
# file seeds 0-4 reach best 200.0, 196.6, 200.0, 199.7, 197.4 within 5,000 steps; 500 warm-up steps
# instead of 1,000 (seed 0: 192.5) or one-step model rollouts (seed 0: 197.2) did not help.
schedule:
  real_ratio: 0.5
sac:
  tau: 0.01
  target_entropy_auto: false
  target_entropy: -0.05
