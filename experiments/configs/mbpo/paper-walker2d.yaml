# Walker2d (jannerm/mbpo; mbrl-lib overrides/mbpo_walker.yaml): 20 SAC updates per env step.
schedule:
  updates_per_step: 20
