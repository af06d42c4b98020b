# issue 16, reports/experiments/student_selection_depth/: the params of ../student_finetune_clearance_decay/
# unchanged (main's with student.finetune.num_envs 256, reward_weights.foot_clearance 5, schedule linear, 2.5 M
# steps, candidates every 0.5 M, 32 selection episodes per level, env.num_threads 1). The training is the same;
# every candidate is saved (code.patch) and scored again afterwards (select_depth.py).
terrain:
  seed: 0
  eval_seed: 1
  train_levels:
    steep_slopes:
      slope_deg_min: 9.0
      slope_deg_max: 18.0
      roughness: 0.015
env:
  num_envs: 64
  reward:
    set: seed000
    weights:
      alive: 0.25
      forward_velocity: 1.0
      feet_air_time: 0.5
      long_swing: 1.0
      orientation: 0.5
      heading: 1.0
      yaw_rate: 0.3
      lateral_velocity: 0.5
  num_threads: 1
teacher:
  seed: 1
  total_timesteps: 7000000
  num_envs: 256
  eval_episodes: 16
  ppo:
    learning_rate: 0.0003
    schedule: linear
    ent_coef: 0.0
    mirror_weight: 1.0
    initial_log_std: -1.0
rollouts:
  seed: 0
  deterministic: true
student:
  seed: 0
  imu: true
  dagger_rounds: 2
  aux_weight: 1.0
  finetune:
    num_envs: 256
    schedule: linear
    reward_weights:
      foot_clearance: 5.0
evaluate:
  seed: 30000
  episodes: 64
ablate:
  schedules:
  - fixed
  - adaptive
  ent_coefs:
  - 0.0
  - 0.01
  seeds:
  - 0
  - 1
  - 2
  - 3
  - 4
  total_timesteps: 1000000
  eval_episodes: 8
  eval_seed: 40000
  cpus_per_variant: 1
  local_cpus: null
  learning_rate: 0.0003
  reward_weights:
    forward_velocity: 1.0
  success_min_distance_m: 5.0
  perturbation:
    levels:
    - steep_slopes
    - hills_rough
    push_velocity: 1.0
    push_interval_s: 4.0
    friction: 0.3
    episodes: null
  bootstrap_seed: 0
  bootstrap_resamples: 2000
