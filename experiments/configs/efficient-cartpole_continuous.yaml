# CartPole: half of each SAC batch from real transitions and two SAC updates per env step. With
# 10 % real data and one update the policy learnt to balance but drifted to the track's end
# (5,000 steps: best evaluation 196.7; with half real data 199.2).
schedule:
  updates_per_step: 2
  real_ratio: 0.5
