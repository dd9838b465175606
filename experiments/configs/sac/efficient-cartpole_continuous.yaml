# CartPole: the faster-moving target critics of CDM's CartPole preset.
sac:
  tau: 0.01
