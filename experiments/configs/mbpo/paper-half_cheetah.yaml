# HalfCheetah (jannerm/mbpo examples/config/halfcheetah/0.py): 40 SAC updates per env step
# (n_train_repeat 40) and SAC's target entropy −3 (target_entropy -3, not −dim(u) = −6).
schedule:
  updates_per_step: 40
sac:
  target_entropy_auto: false
  target_entropy: -3
