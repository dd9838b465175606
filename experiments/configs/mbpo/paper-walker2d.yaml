# Walker2d (jannerm/mbpo examples/config/walker2d/0.py): 20 SAC updates per env step
# (n_train_repeat 20) and SAC's target entropy −3 (target_entropy -3, not −dim(u) = −6).
schedule:
  updates_per_step: 20
sac:
  target_entropy_auto: false
  target_entropy: -3
