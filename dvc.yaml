# The pipeline. Each stage is one `quadrl` command; deps list the data it reads and every repository file its
# code imports (tests/test_architecture.py checks them against the imports; `python -m tests.import_graph
# --write` regenerates them), params the params.yaml sections it reads. Reports (text and images) are committed to git
# (cache: false), and so are the small final models (data/teacher, data/student, data/ablate), so that a fresh
# clone has every result; terrains, rollouts and Rerun recordings live in the DVC cache and regenerate.
stages:
  terrain:
    cmd: quadrl terrain --params params.yaml --out data/terrain --previews reports/terrain --recording data/recordings/terrain.rrd
    deps:
      - pipeline/errors.py
      - pipeline/files.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/runs/__init__.py
      - pipeline/runs/terrain.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/preview.py
      - pipeline/terrain/store.py
      - pipeline/viz/__init__.py
      - pipeline/viz/meshes.py
      - pipeline/viz/recording.py
      - pipeline/viz/rrd_bytes.py
      - pipeline/viz/terrains.py
      - stages/common.py
      - stages/terrain.py
    params:
      - terrain
    outs:
      - data/terrain
      - data/recordings/terrain.rrd
      - reports/terrain:
          cache: false
  teacher:
    cmd: quadrl teacher --params params.yaml --terrain data/terrain --out data/teacher --checkpoints data/checkpoints/teacher --log reports/teacher/training.csv --metrics reports/teacher/metrics.json --timing reports/timing/teacher.json --no-progress
    deps:
      - data/terrain
      - assets/go2.xml
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/mirror.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/episodes.py
      - pipeline/files.py
      - pipeline/hashing.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/teacher.py
      - pipeline/scene.py
      - pipeline/seeds.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/algorithm.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/model_file.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/policy.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/teacher/symmetry.py
      - pipeline/teacher/train.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - stages/common.py
      - stages/teacher.py
    params:
      - env
      - teacher
    outs:
      - data/teacher:
          cache: false
      - reports/timing/teacher.json:
          cache: false
      - reports/teacher/metrics.json:
          cache: false
      - reports/teacher/training.csv:
          cache: false
  rollouts:
    cmd: quadrl rollouts --params params.yaml --teacher data/teacher --terrain data/terrain --out data/rollouts --timing reports/timing/rollouts.json
    deps:
      - data/teacher
      - data/terrain
      - assets/go2.xml
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/episodes.py
      - pipeline/files.py
      - pipeline/hashing.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/rollouts.py
      - pipeline/scene.py
      - pipeline/seeds.py
      - pipeline/student/__init__.py
      - pipeline/student/collect.py
      - pipeline/student/dataset.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/policy.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - stages/common.py
      - stages/rollouts.py
    params:
      - env
      - rollouts
    outs:
      - data/rollouts
      - reports/timing/rollouts.json:
          cache: false
  student:
    cmd: quadrl student --params params.yaml --rollouts data/rollouts --teacher data/teacher --terrain data/terrain --out data/student --log reports/student/training.csv --finetune-log reports/student/finetune.csv --metrics reports/student/metrics.json --timing reports/timing/student.json
    deps:
      - data/rollouts
      - data/teacher
      - data/terrain
      - assets/go2.xml
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/mirror.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/comparison.py
      - pipeline/evaluation/episodes.py
      - pipeline/files.py
      - pipeline/hashing.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/student.py
      - pipeline/scene.py
      - pipeline/seeds.py
      - pipeline/student/__init__.py
      - pipeline/student/collect.py
      - pipeline/student/dataset.py
      - pipeline/student/export.py
      - pipeline/student/finetune.py
      - pipeline/student/history.py
      - pipeline/student/network.py
      - pipeline/student/progress.py
      - pipeline/student/selection.py
      - pipeline/student/spec.py
      - pipeline/student/train.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/algorithm.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/model_file.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/policy.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/teacher/symmetry.py
      - pipeline/teacher/train.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - stages/common.py
      - stages/student.py
    params:
      - env
      - rollouts
      - student
      - teacher.eval_episodes
      - teacher.ppo
    outs:
      - data/student:
          cache: false
      - reports/timing/student.json:
          cache: false
      - reports/student/metrics.json:
          cache: false
      - reports/student/training.csv:
          cache: false
      - reports/student/finetune.csv:
          cache: false

  evaluate:
    cmd: quadrl evaluate --params params.yaml --teacher data/teacher --student data/student --terrain data/terrain --metrics reports/metrics.json --table reports/evaluation --recordings data/recordings/evaluation --timing reports/timing/evaluate.json
    deps:
      - data/teacher
      - data/student
      - data/terrain
      - assets/go2.xml
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/episodes.py
      - pipeline/evaluation/metrics.py
      - pipeline/evaluation/trace.py
      - pipeline/files.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/reporting/__init__.py
      - pipeline/reporting/tables.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/evaluate.py
      - pipeline/scene.py
      - pipeline/student/__init__.py
      - pipeline/student/dataset.py
      - pipeline/student/export.py
      - pipeline/student/history.py
      - pipeline/student/network.py
      - pipeline/student/spec.py
      - pipeline/student/train.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/policy.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - pipeline/viz/__init__.py
      - pipeline/viz/episode.py
      - pipeline/viz/meshes.py
      - pipeline/viz/recording.py
      - pipeline/viz/rrd_bytes.py
      - stages/common.py
      - stages/evaluate.py
    params:
      - env
      - teacher
      - evaluate
    outs:
      - data/recordings/evaluation
      - reports/evaluation:
          cache: false
      - reports/timing/evaluate.json:
          cache: false
      - reports/metrics.json:
          cache: false
  ablate:
    cmd: quadrl ablate --params params.yaml --terrain data/terrain --out data/ablate --checkpoints data/checkpoints/ablate --timing reports/timing/ablate
    deps:
      - data/terrain
      - assets/go2.xml
      - pipeline/cluster.py
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/mirror.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/episodes.py
      - pipeline/evaluation/metrics.py
      - pipeline/evaluation/perturbation.py
      - pipeline/evaluation/trace.py
      - pipeline/files.py
      - pipeline/hashing.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/ablate.py
      - pipeline/runs/ablate_grid.py
      - pipeline/scene.py
      - pipeline/seeds.py
      - pipeline/sources.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/algorithm.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/model_file.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/policy.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/teacher/symmetry.py
      - pipeline/teacher/train.py
      - pipeline/teacher/value_error.py
      - pipeline/teacher/variants.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - stages/ablate.py
      - stages/common.py
    params:
      - env
      - teacher
      # the whole section (a key missing from params.yaml takes its default); a change that no variant's
      # config record sees (the report's bootstrap, placement) reruns the stage, which then trains nothing
      - ablate
    outs:
      # persist: finished variants stay between runs; the stage retrains only those whose config changed.
      # cache: false: the small final models are committed with git (see .gitignore)
      - data/ablate:
          cache: false
          persist: true
      - reports/timing/ablate:
          cache: false
          persist: true
  report:
    cmd: quadrl report --params params.yaml --reports reports --rollouts data/rollouts --ablation data/ablate
    deps:
      - reports/terrain
      - reports/teacher/training.csv
      - reports/teacher/metrics.json
      - reports/student/training.csv
      - reports/student/finetune.csv
      - reports/student/metrics.json
      - reports/metrics.json
      - reports/evaluation
      - data/rollouts/manifest.json
      - data/ablate
      - reports/timing/teacher.json
      - reports/timing/rollouts.json
      - reports/timing/student.json
      - reports/timing/evaluate.json
      - reports/timing/ablate
      - assets/go2.xml
      - pipeline/env/__init__.py
      - pipeline/env/command.py
      - pipeline/env/core.py
      - pipeline/env/curriculum.py
      - pipeline/env/mirror.py
      - pipeline/env/noise.py
      - pipeline/env/observation_table.py
      - pipeline/env/observations.py
      - pipeline/env/randomization.py
      - pipeline/env/rewards.py
      - pipeline/env/sensing.py
      - pipeline/env/stepping.py
      - pipeline/env/terrain_sampling.py
      - pipeline/env/vec_env.py
      - pipeline/errors.py
      - pipeline/evaluation/__init__.py
      - pipeline/evaluation/comparison.py
      - pipeline/files.py
      - pipeline/hashing.py
      - pipeline/loading.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/evaluate.py
      - pipeline/params/student.py
      - pipeline/params/teacher.py
      - pipeline/params/terrain.py
      - pipeline/reporting/__init__.py
      - pipeline/reporting/ablation.py
      - pipeline/reporting/claims.py
      - pipeline/reporting/figures.py
      - pipeline/reporting/headline.py
      - pipeline/reporting/inputs.py
      - pipeline/reporting/readme.py
      - pipeline/reporting/stats.py
      - pipeline/reporting/tables.py
      - pipeline/reporting/timing.py
      - pipeline/robot.py
      - pipeline/runs/__init__.py
      - pipeline/runs/report.py
      - pipeline/scene.py
      - pipeline/seeds.py
      - pipeline/teacher/__init__.py
      - pipeline/teacher/algorithm.py
      - pipeline/teacher/checkpoints.py
      - pipeline/teacher/guard.py
      - pipeline/teacher/model_file.py
      - pipeline/teacher/monitor.py
      - pipeline/teacher/ppo.py
      - pipeline/teacher/schedules.py
      - pipeline/teacher/symmetry.py
      - pipeline/teacher/train.py
      - pipeline/teacher/variants.py
      - pipeline/terrain/__init__.py
      - pipeline/terrain/generate.py
      - pipeline/terrain/heightfield.py
      - pipeline/terrain/store.py
      - pipeline/timing.py
      - stages/common.py
      - stages/report.py
    params:
      - env
      - teacher
      - student
      - ablate
    outs:
      - reports/README.md:
          cache: false
      - reports/figures:
          cache: false
      - reports/ablation/runs.csv:
          cache: false
      - reports/ablation/summary.csv:
          cache: false
      - reports/timing/summary.md:
          cache: false
      - reports/ablation/curves:
          cache: false
      - reports/headline.json:
          cache: false

# `dvc metrics show` and `dvc exp show` list these files in this order: the headline first (per level teacher
# and student distance and falls, ratio, gap, and the claim verdicts; pipeline/reporting/headline.py), then
# the teacher's and the student's own stage evaluations (16 episodes each). The evaluate stage's full table
# (reports/metrics.json: every metric, reward term and foot, about 190 columns) is an ordinary output; show it
# with `dvc metrics show reports/metrics.json` or compare it with `dvc metrics diff --targets reports/metrics.json`.
metrics:
  - reports/headline.json
  - reports/teacher/metrics.json
  - reports/student/metrics.json

# `dvc plots show`: every plot names its x and its y (DVC would otherwise plot the last column of the file).
# Quantities share a plot only where they share a unit and a scale.
plots:
  - teacher_return:
      title: Teacher mean episode return
      x: timesteps
      y:
        reports/teacher/training.csv: mean_return
  - teacher_speed_and_falls:
      title: Teacher forward velocity (m/s) and fall rate (share of finished episodes)
      x: timesteps
      y:
        reports/teacher/training.csv: [forward_velocity, fall_rate]
  - teacher_curriculum:
      title: Teacher curriculum, share of robots on each level
      x: timesteps
      y:
        reports/teacher/training.csv: [level_flat, level_gentle_slopes, level_steep_slopes, level_hills_rough]
  - teacher_update_size:
      title: Teacher PPO update size, approx KL and clip fraction
      x: timesteps
      y:
        reports/teacher/training.csv: [approx_kl, clip_fraction]
  - teacher_value_fit:
      title: Teacher critic, explained variance of the returns
      x: timesteps
      y:
        reports/teacher/training.csv: explained_variance
  - teacher_learning_rate:
      title: Teacher learning rate (flat under teacher.ppo.schedule fixed)
      x: timesteps
      y:
        reports/teacher/training.csv: learning_rate
  - student_losses:
      title: Student action MSE to the teacher (train and held-out streams), BC then DAgger
      x: epoch
      y:
        reports/student/training.csv: [train_action_mse, validation_action_mse]
  - student_finetune_distance:
      title: Student PPO fine-tuning, distance walked per episode (m)
      x: timesteps
      y:
        reports/student/finetune.csv: distance
  - student_finetune_falls:
      title: Student PPO fine-tuning, falls per finished episode
      x: timesteps
      y:
        reports/student/finetune.csv: fall_rate
  # One line per cell of ablate.schedules x ablate.ent_coefs (params.yaml; the report writes one file per
  # cell, mean over seeds). DVC reads no folder here, so a new cell needs its line (tests/test_dvc_plots.py).
  - ablation_return:
      title: Ablation, mean episode return over seeds per schedule and entropy coefficient
      x: timesteps
      y:
        reports/ablation/curves/fixed-ent0.0.csv: mean_return
        reports/ablation/curves/fixed-ent0.01.csv: mean_return
        reports/ablation/curves/adaptive-ent0.0.csv: mean_return
        reports/ablation/curves/adaptive-ent0.01.csv: mean_return
  # The adaptive schedule's learning rate in the ablation runs of the first seed, one per entropy coefficient
  # (the training logs are DVC outputs: present after `dvc repro` or `dvc pull`).
  - ablation_learning_rate:
      title: Ablation, learning rate of the adaptive schedule (KL rule, floor 1e-5), seed 0
      x: timesteps
      y:
        data/ablate/adaptive-ent0.0-seed0/training.csv: learning_rate
        data/ablate/adaptive-ent0.01-seed0/training.csv: learning_rate
