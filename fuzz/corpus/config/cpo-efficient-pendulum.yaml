algo: cpo
cpo:
  cost_limit: 8
  gamma: 0.9
  cost_gamma: 0.9
  max_kl: 0.02
