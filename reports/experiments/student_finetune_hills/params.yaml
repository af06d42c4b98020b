# Parameters of the pipeline, one section per stage. Every key left out takes the default documented in
# pipeline/params/ (run `quadrl params` to see them all). Change values here or with `dvc exp run -S key=value`.
terrain:
  seed: 0
  eval_seed: 1
  # The teacher trains on ramps of 9-18 degrees, steeper than the 9-14 it is judged on (the evaluation terrains
  # keep `levels`): on 9-14 degree training its steep-slope falls spread over 0-36 % with the seed, on 9-18 over
  # 0-8 % (3 seeds, 2 x 64 episodes each; reports/experiments/teacher_linear_256robots_steep18_seed0/). A level
  # given here replaces the whole level, so its other keys are the defaults written out.
  train_levels:
    steep_slopes:
      slope_deg_min: 9.0
      slope_deg_max: 18.0
      roughness: 0.015
env:
  num_envs: 64
  reward:
    set: seed000
    # The seed document's J alone has no positive term but speed, and the robot learns to fall at once
    # (measured: 100 % falls, 62-step episodes after 0.3 M steps). These extra terms, each documented in
    # pipeline/env/rewards.py, make standing worth something, stepping on all four feet pay, and keep the
    # robot on a straight course (without them it veered off the side of the terrain within 5 s).
    # forward_velocity 1.0 (default 0.4): with the teacher recipe below it walks 1.31-1.43 m/s on flat.
    weights:
      alive: 0.25
      forward_velocity: 1.0
      feet_air_time: 0.5
      long_swing: 1.0
      orientation: 0.5
      heading: 1.0
      yaw_rate: 0.3
      lateral_velocity: 0.5
# The teacher recipe of issue 16 (reports/experiments/teacher_adoption/): of five seeds of it, seeds 1 and 4 met
# every fall and speed bar on evaluation seeds 30000 and 31000 and none fell above 20 % on a level. Seed 1 was
# chosen from the five on those episodes (it alone also has an even gait), so it was tested again on episodes
# and a terrain no run had used before adoption (PREREGISTERED.md and RESULT.md there).
teacher:
  seed: 1
  total_timesteps: 7000000
  # 256 robots per PPO update (8,192 samples, minibatches of 2,048) instead of env.num_envs 64.
  num_envs: 256
  eval_episodes: 16
  ppo:
    learning_rate: 0.0003
    # Linear decay to 0, not the seed's `adaptive` KL rule: in every adaptive run of the ablation (1 M steps)
    # that rule cut the rate below 1e-4 by the second iteration and held it at its 1e-5 floor in 21-38 % of the
    # iterations (column learning_rate of data/ablate/adaptive-*/training.csv). With a fixed rate the 7 M-step
    # teacher fell on steep slopes in 73-81 % and 6-8 % of the episodes (2 seeds, 64 robots).
    schedule: linear
    ent_coef: 0.0
    # The mirror-symmetry loss (pipeline/teacher/symmetry.py): without it every seed limped left against right
    # (contact spread 0.07-0.18) and drifted off its heading by up to 12 degrees; with it, mirror error 0.03 and
    # mean yaw 0.0 degrees on all five seeds.
    mirror_weight: 1.0
    # Exploration noise std 0.37 (0.18 rad of joint target) instead of the default 0.61. With the corrected
    # inertia the default's random actions cost more per step than the alive bonus pays, and the teacher
    # learned to fall within 7 control steps (0.76 M steps, every episode a fall); at -1.0 it walked at
    # 0.48 m/s by 0.5 M steps (1.2 M-step probes, one seed each).
    initial_log_std: -1.0
rollouts:
  seed: 0
  deterministic: true
student:
  seed: 0
  imu: true
  # Two DAgger rounds, then 2.5 M steps of PPO fine-tuning with the teacher's critic (student.finetune): on the
  # hard levels the fine-tuning walked 2x farther than DAgger alone (student-stage check, 16 episodes).
  dagger_rounds: 2
  # Regressing the privileged observation from the history (weight 1) lifted the distance ratio on
  # hills_rough from 0.33 to 0.65 and gentle_slopes from 0.94 to 0.95 with no extra falls (same teacher).
  aux_weight: 1.0
  # The fine-tuning recipe of reports/experiments/, each change pre-registered and judged on 64 evaluation
  # episodes per level on evaluation seeds 30000 and 31000 (two student seeds a side, paired DAgger students):
  finetune:
    # 256 robots per PPO update, as the teacher's (8,192 samples instead of 2,048): hills_rough falls 17 of 256
    # against 73, one-sided Fisher p = 0.0001 (student_finetune_256robots/).
    num_envs: 256
    # The foot-clearance penalty (weight 5) in the fine-tuning only: the blind student stumbles at the foot of a
    # ramp it cannot see; steep-slope falls 25 of 256 against 55, p = 0.0002 (student_finetune_clearance/).
    reward_weights:
      foot_clearance: 5.0
    # The rate decaying linearly to 0, as the teacher's: the largest drop between successive candidates 0.06-0.08
    # against 0.03-0.59 at the fixed rate; hard-level falls 34 of 512 against 49 (student_finetune_clearance_decay/).
    # The recipe clears issue 16's bar on 1 of 6 student seeds (the fixed-rate 64-robot one: 0 of 5).
    schedule: linear
    # The exploration noise the teacher ended its training with (log std -1.4, std 0.25) instead of -1.0: hard-level
    # falls 64 of 1024 against 88 (p = 0.026), steep slopes 15 against 44; 2 of 4 student seeds clear the bar
    # against 1 of 5 (student_finetune_std/, pre-registered; its seed 0 is this student and misses on hills_rough).
    log_std: -1.4
    # student_finetune_hills (pre-registered): the fine-tuning's hills_rough with amplitude 0.5 instead of 0.3, the
    # same hills scaled (95th-percentile cross slope 14.1 degrees in the walked corridor instead of 10.7).
    train_levels:
      hills_rough:
        hill_amplitude: 0.5
        hill_wavelength: 6.0
        roughness: 0.03
evaluate:
  seed: 30000
  episodes: 64
ablate:
  # One `ablate` stage trains the grid schedules x ent_coefs x seeds as Ray tasks; a finished variant whose
  # configuration did not change is never retrained.
  schedules: [fixed, adaptive]
  ent_coefs: [0.0, 0.01]
  seeds: [0, 1, 2, 3, 4]
  total_timesteps: 1000000
  eval_episodes: 8
  # Every variant is evaluated on the same episodes (level k: eval_seed + k).
  eval_seed: 40000
  # CPU cores per variant (its simulation threads); variants at once = local_cpus // cpus_per_variant.
  cpus_per_variant: 1
  # CPU cores of the Ray instance started here when no --address / RAY_ADDRESS is given (null: all cores).
  local_cpus: null
  # Both schedules start from the same rate, so that only the schedule differs: the teacher's 3e-4, not the
  # seed document's 5e-4, at which the default cell stood still up to 3 M steps (quadrl ablate-budget).
  learning_rate: 0.0003
  # Reward weights of every variant, laid over env.reward.weights (today the teacher's own 1.0, written out so
  # that the ablation keeps it if the teacher's changes). At forward_velocity 0.4 the default cell walked
  # (>= 15 m on flat) on 2 of 10 seeds at 1 M steps, at 1.0 on 9 of 10 (one-sided Fisher p = 0.0027,
  # reports/experiments/forward_weight/). Its robots stay at ablate.num_envs (default 64), not the teacher's 256.
  reward_weights:
    forward_velocity: 1.0
  # Success in the ablation's evaluation: no fall and at least this far forward (m); standing still fails.
  success_min_distance_m: 5.0
  # Each variant is evaluated again on the hard levels under pushes it was not trained for (up to 1 m/s every
  # 4 s; training: 0.4 m/s every 8 s) and on low friction (0.3; training 0.6-1.2). episodes null: eval_episodes.
  perturbation:
    levels: [steep_slopes, hills_rough]
    push_velocity: 1.0
    push_interval_s: 4.0
    friction: 0.3
    episodes: null
  bootstrap_seed: 0
  bootstrap_resamples: 2000
