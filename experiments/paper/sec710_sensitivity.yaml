# Section 7.10: hyperparameter sensitivity of CDM on Pendulum, one parameter at a time around the
# defaults (alpha 0.95, sigma_perturb 0.01, beta_stab0 0.1, lambda_eig 0.001; `default` is all four).
#
# sigma_perturb: with the default exact JVP displacements (`displacement.method: jvp`) the displacement
# scale cancels: delta_{t+1} = J xi is linear in xi and both loss forms divide by E_t's scale, so every
# sigma gives the same losses. The sigma variants therefore use the paper's finite differences, with
# `sigma_fd_0.01` as their reference.
# beta_stab0: the adaptive weight is clamped to [stability.beta_stab_min, beta_stab_max] = [0.05, 2] (the
# paper's range) at each adaptation, so 0.01 is raised to 0.05 at its first adaptation.
#
# Paper scale: 18 variants x 5 seeds = 90 runs.
# Scale `cpu`: 10,000 env steps (table4_final.yaml's Pendulum budget, so `default` repeats its CDM
# runs), 3 seeds, 54 runs of about 4.2 min beside another run (25 s per 1,000 steps): 227 core-minutes,
# about 115 minutes with two runs at a time.
description: "Section 7.10: sensitivity to alpha, sigma_perturb (finite differences), beta_stab0 and lambda_eig, one at a time, CDM on Pendulum"
base:
  preset: paper
  steps: 500000
  env.name: pendulum
axes:
  seed: [42, 123, 456, 789, 1337]
variants:
  default: {algo: cdm}
  alpha_0.90: {algo: cdm, contraction.alpha: 0.90}
  alpha_0.93: {algo: cdm, contraction.alpha: 0.93}
  alpha_0.97: {algo: cdm, contraction.alpha: 0.97}
  alpha_0.98: {algo: cdm, contraction.alpha: 0.98}
  sigma_fd_0.001: {algo: cdm, displacement.method: finite_difference, displacement.sigma: 0.001}
  sigma_fd_0.005: {algo: cdm, displacement.method: finite_difference, displacement.sigma: 0.005}
  sigma_fd_0.01: {algo: cdm, displacement.method: finite_difference, displacement.sigma: 0.01}
  sigma_fd_0.02: {algo: cdm, displacement.method: finite_difference, displacement.sigma: 0.02}
  sigma_fd_0.05: {algo: cdm, displacement.method: finite_difference, displacement.sigma: 0.05}
  beta0_0.01: {algo: cdm, stability.beta_stab_init: 0.01}
  beta0_0.05: {algo: cdm, stability.beta_stab_init: 0.05}
  beta0_0.2: {algo: cdm, stability.beta_stab_init: 0.2}
  beta0_0.5: {algo: cdm, stability.beta_stab_init: 0.5}
  lambda_eig_0.0001: {algo: cdm, contraction.lambda_eig: 0.0001}
  lambda_eig_0.0005: {algo: cdm, contraction.lambda_eig: 0.0005}
  lambda_eig_0.005: {algo: cdm, contraction.lambda_eig: 0.005}
  lambda_eig_0.01: {algo: cdm, contraction.lambda_eig: 0.01}
scales:
  cpu:
    base: {preset: efficient, steps: 10000}
    axes:
      seed: [0, 1, 2]
