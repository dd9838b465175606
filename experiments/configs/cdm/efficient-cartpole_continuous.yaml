# CartPole: half of each SAC batch from real transitions and faster-moving target critics. With
# the default 10 % real data the policy learnt to balance but drifted to the end of the track
# (5,000 steps: best evaluation 196.7, final 192.4); two SAC updates per env step made it worse
# (best 200 early, final 102.7), with or without the stability term.
schedule:
  real_ratio: 0.5
sac:
  tau: 0.01
