# HalfCheetah (jannerm/mbpo static config; mbrl-lib overrides/mbpo_halfcheetah.yaml): 40 SAC updates
# per env step in the original (mbrl-lib: 10), SAC networks 2 × 512 in mbrl-lib; 1,000-step episodes.
schedule:
  updates_per_step: 40
