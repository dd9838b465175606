# Table 4 / Figure 3: final performance after 500k env steps, 8 algorithms plus CDM without the
# contraction term, 5 environments, 5 seeds (the paper's seeds, Appendix C.4).
#
# Scale `cpu` is the main results grid on a two-core machine: 9 variants x 5 environments x 3 seeds
# = 135 runs, preset `efficient`, one budget per environment shared by every algorithm (equal env
# steps). Target: about six hours with two runs at a time = 12 core-hours = 5.3 core-minutes per run.
#
# Cost per 1,000 env steps of one run while a second run uses the other core (seconds), from the
# the measurements of docs/results.md (two runs at a time where measured; otherwise a one-run figure x 1.3-1.6):
#   cdm          Pendulum 25 (make run: 236 s for 15,000 steps alone; preset comment: <= 10 min);
#                CartPole 60 (189-514 s per 5,000, two at a time); Reacher 28, HalfCheetah 30,
#                Walker2d 33 (per 250 steps: 100 x 14.5 ms ensemble + 25 x 23.6 ms metric + 250 x 9.0 ms
#                SAC + 62 x 10 ms stability term + 10 evaluation episodes, then x 1.3)
#   cdm_no_contraction  about 2-10 less than cdm (no stability term)
#   learned_ccm  Pendulum 30 (414-467 s per 15,000); CartPole 30; Reacher 55, HalfCheetah 75, Walker2d 78
#                (C3M's A_cl takes n forward-mode passes: estimated, not measured)
#   sac          Pendulum 15 (249-476 s per 15,000 beside builds); CartPole 10 (33-42 s per 5,000);
#                Reacher 12, HalfCheetah 15, Walker2d 18 (9.0 ms per update, BM_SacUpdate/17/6)
#   td3          8 (108-122 s per 15,000 on Pendulum); HalfCheetah 12, Walker2d 18 (30 evaluation episodes)
#   mbpo         Pendulum, CartPole, Reacher 45 + 3.5 per 1,000 steps of data (model refits on all data:
#                757-835 s per 10,000 on Pendulum, 231-256 s per 5,000 on CartPole); HalfCheetah 40
#                (2,401 s per 50,000, its own preset); Walker2d 50 + 5 per 1,000 steps of data
#   pets         ~150 ms per planned action (Pendulum, beside another run) + refits of 25 epochs on all
#                data; measured 2,443 s per 5,000 on Pendulum, 542-923 s per 2,000 on CartPole.
#                Refits every 50 steps grow with the square of the budget (10,000 Pendulum steps would
#                be ~2 h per run), so the rules below refit every 250 env steps (1,000 on the MuJoCo
#                tasks, pets/paper-half_cheetah's cadence) and evaluate less often: then
#                Pendulum/CartPole 186 + 10 x (budget in 1,000s), Reacher 245 + 12 x, MuJoCo ~290
#   ppo, cpo     < 1 (PPO: 21-26 s per 100,000 on CartPole; CPO: 25-39 s per 200,000 on Pendulum)
#
# Minutes per run at the budgets below (Pendulum 10k, CartPole 5k, Reacher 5k, HalfCheetah 5k, Walker2d 5k):
#                        Pendulum  CartPole  Reacher  HalfCheetah  Walker2d
#   cdm                     4.2      5.0       2.3       2.5         2.8
#   cdm_no_contraction      3.8      4.2       2.1       2.2         2.5
#   learned_ccm             5.0      2.5       4.6       6.2         6.5
#   sac                     2.5      0.8       1.0       1.2         1.5
#   td3                     1.3      0.7       0.7       1.0         1.5
#   ppo, cpo               <0.5     <0.5      <0.5      <0.5        <0.5
#   mbpo                   13.3      5.2       5.2       3.4         6.2
#   pets                   47.0     19.0      24.5      20.5        20.5
#   per seed               77.4     37.5      40.5      37.4        41.7   = 234 min
# (Measured since: PETS's Pendulum seed 0 took 65.7 min beside another run, not 47; MBPO 20.8 min,
# CDM 5.6-7.8 min, SAC 3.7 min, TD3 2.9 min. The grid may take longer than estimated.)
# x 3 seeds = 703 core-minutes = 11.7 core-hours: about 5.9 hours with two runs at a time
# (5.2 core-minutes per run on average). The estimates are good to about +-50 %.
#
# Six hours do not hold all of it at budgets where every method learns: PETS plans every action and
# takes 56 % of the grid, so the MuJoCo budgets stay at 5,000 env steps, 1 % of the paper's 500k
# (SAC on HalfCheetah is at 46 after 10,000 steps and 1,198 after 20,000 in the run of docs/results.md). On
# the MuJoCo tasks the cpu grid shows the start of learning only. Pendulum 10,000 is MBPO's measured
# budget (final >= -200 for seeds 0-2); CDM, learned CCM, SAC and TD3 were measured at 15,000. CartPole
# 5,000: CDM reaches 200 by 4,250 steps for seeds 0-4, MBPO reaches 200, SAC 192.7-200 (best). PPO and
# CPO need 100,000-200,000 steps on these tasks (docs/results.md), so at these budgets they have not learned.
description: "Table 4 / Figure 3: final performance, 8 algorithms + CDM without contraction, 5 environments"
base:
  preset: paper
  steps: 500000
# Seed first: the product runs every environment and method once before any second seed.
axes:
  seed: [42, 123, 456, 789, 1337]
  env.name: [pendulum, cartpole_continuous, reacher, half_cheetah, walker2d]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
  learned_ccm: {algo: learned_ccm}
  mbpo: {algo: mbpo}
  pets: {algo: pets}
  sac: {algo: sac}
  td3: {algo: td3}
  ppo: {algo: ppo}
  cpo: {algo: cpo}
scales:
  cpu:
    base: {preset: efficient}
    axes:
      seed: [0, 1, 2]
    when:
      - match: {env.name: pendulum}
        set: {steps: 10000}
      - match: {env.name: cartpole_continuous}
        set: {steps: 5000}
      - match: {env.name: reacher}
        set: {steps: 5000}
      - match: {env.name: half_cheetah}
        set: {steps: 5000}
      - match: {env.name: walker2d}
        set: {steps: 5000}
      # HalfCheetah: the same 1,000 random warm-up steps as CDM and learned CCM (their presets), instead
      # of the HalfCheetah presets' 5,000 (SAC, MBPO) and 25,000 (TD3), which would leave these
      # algorithms random for the whole 5,000-step budget; an evaluation every 1,000 env steps.
      - match: {env.name: half_cheetah, algo: sac}
        set: {schedule.warmup_steps: 1000, schedule.iteration_steps: 1000}
      - match: {env.name: half_cheetah, algo: td3}
        set: {schedule.warmup_steps: 1000, schedule.iteration_steps: 1000}
      - match: {env.name: half_cheetah, algo: mbpo}
        set: {schedule.warmup_steps: 1000}
      # PETS: the model refitted every 250 env steps (the model cadence of the CDM, learned CCM and MBPO
      # presets) instead of 50, an evaluation every 2,500 env steps; on the MuJoCo tasks every 1,000
      # steps after one 1,000-step random trial (pets/paper-half_cheetah.yaml), one evaluation episode
      # every 5,000 steps. Not measured; the planner is the efficient preset's.
      - match: {algo: pets, env.name: pendulum}
        set: {schedule.train_every: 250, eval.every: 10}
      - match: {algo: pets, env.name: cartpole_continuous}
        set: {schedule.train_every: 250, eval.every: 10}
      - match: {algo: pets, env.name: reacher}
        set: {schedule.train_every: 250, eval.every: 10}
      - match: {algo: pets, env.name: half_cheetah}
        set: {schedule.train_every: 1000, schedule.warmup_steps: 1000, eval.every: 5, eval.episodes: 1}
      - match: {algo: pets, env.name: walker2d}
        set: {schedule.train_every: 1000, schedule.warmup_steps: 1000, eval.every: 5, eval.episodes: 1}
