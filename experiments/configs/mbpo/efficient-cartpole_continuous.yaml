# CartPole: mbrl-lib's MBPO CartPole target entropy (overrides/mbpo_cartpole.yaml: sac_target_entropy
# −0.05 instead of −dim(u) = −1) and the faster-moving target critics of CDM's CartPole preset.
# Measured (docs/results.md): with the default −1 and τ 0.005 seed 2 peaked at 193.2 within 5,000 steps;
# with this file seeds 0, 1, 2 reach 200 and end at 200 (231–260 s each, two runs at a time).
sac:
  target_entropy_auto: false
  target_entropy: -0.05
  tau: 0.01
