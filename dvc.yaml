# The pipeline. Each stage is one `quadrl` command; deps list the library modules it imports (stages that
# never read the student's parameters leave out pipeline/params/student.py), params its whole params.yaml
# section. Reports (text and images) are committed to git (cache: false); data, models and Rerun recordings
# live in the DVC cache.
stages:
  terrain:
    cmd: quadrl terrain --params params.yaml --out data/terrain --previews reports/terrain --recording data/recordings/terrain.rrd
    deps:
      - stages/terrain.py
      - stages/common.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/terrain.py
      - pipeline/params/teacher.py
      - pipeline/params/evaluate.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/viz/__init__.py
      - pipeline/viz/recording.py
      - pipeline/viz/meshes.py
    params:
      - terrain
    outs:
      - data/terrain
      - data/recordings/terrain.rrd
      - reports/terrain:
          cache: false
  teacher:
    cmd: quadrl teacher --params params.yaml --terrain data/terrain --out data/teacher --checkpoints data/checkpoints/teacher --log reports/teacher/training.csv --metrics reports/teacher/metrics.json --no-progress
    deps:
      - data/terrain
      - stages/teacher.py
      - stages/common.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/terrain.py
      - pipeline/params/teacher.py
      - pipeline/params/evaluate.py
      - pipeline/env
      - pipeline/teacher
      - pipeline/evaluation
      - pipeline/robot.py
      - pipeline/scene.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/hashing.py
      - assets/go2.xml
    params:
      - env
      - teacher
    outs:
      - data/teacher
      - data/checkpoints/teacher:
          persist: true
          cache: false
    metrics:
      - reports/teacher/metrics.json:
          cache: false
    plots:
      - reports/teacher/training.csv:
          cache: false
          x: timesteps
  rollouts:
    cmd: quadrl rollouts --params params.yaml --teacher data/teacher --terrain data/terrain --out data/rollouts
    deps:
      - data/teacher
      - data/terrain
      - stages/rollouts.py
      - stages/common.py
      - pipeline/params
      - pipeline/env
      - pipeline/student
      - pipeline/evaluation
      - pipeline/teacher
      - pipeline/robot.py
      - pipeline/scene.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/hashing.py
      - assets/go2.xml
    params:
      - env
      - rollouts
    outs:
      - data/rollouts
  student:
    cmd: quadrl student --params params.yaml --rollouts data/rollouts --teacher data/teacher --terrain data/terrain --out data/student --log reports/student/training.csv --finetune-log reports/student/finetune.csv --metrics reports/student/metrics.json
    deps:
      - data/rollouts
      - data/teacher
      - data/terrain
      - stages/student.py
      - stages/common.py
      - pipeline/params
      - pipeline/env
      - pipeline/student
      - pipeline/evaluation
      - pipeline/teacher
      - pipeline/robot.py
      - pipeline/scene.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/hashing.py
      - assets/go2.xml
    params:
      - env
      - rollouts
      - student
      - teacher.eval_episodes
      - teacher.ppo
    outs:
      - data/student
    metrics:
      - reports/student/metrics.json:
          cache: false
    plots:
      - reports/student/training.csv:
          cache: false
          x: epoch
      - reports/student/finetune.csv:
          cache: false
          x: timesteps

  evaluate:
    cmd: quadrl evaluate --params params.yaml --teacher data/teacher --student data/student --terrain data/terrain --metrics reports/metrics.json --table reports/evaluation --recordings data/recordings/evaluation
    deps:
      - data/teacher
      - data/student
      - data/terrain
      - stages/evaluate.py
      - stages/common.py
      - pipeline/student
      - pipeline/viz
      - pipeline/reporting/tables.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/terrain.py
      - pipeline/params/teacher.py
      - pipeline/params/evaluate.py
      - pipeline/env
      - pipeline/evaluation
      - pipeline/teacher
      - pipeline/robot.py
      - pipeline/scene.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/hashing.py
      - assets/go2.xml
    params:
      - env
      - teacher
      - evaluate
    outs:
      - data/recordings/evaluation
      - reports/evaluation:
          cache: false
    metrics:
      - reports/metrics.json:
          cache: false
  ablate:
    matrix:
      schedule: ${ablate.schedules}
      ent_coef: ${ablate.ent_coefs}
      seed: ${ablate.seeds}
    cmd: quadrl ablate --params params.yaml --schedule ${item.schedule} --ent-coef ${item.ent_coef} --seed ${item.seed} --terrain data/terrain --out data/ablate/${item.schedule}-ent${item.ent_coef}-seed${item.seed} --checkpoints data/checkpoints/ablate/${item.schedule}-ent${item.ent_coef}-seed${item.seed}
    deps:
      - data/terrain
      - stages/ablate.py
      - stages/common.py
      - pipeline/params/__init__.py
      - pipeline/params/base.py
      - pipeline/params/env.py
      - pipeline/params/terrain.py
      - pipeline/params/teacher.py
      - pipeline/params/evaluate.py
      - pipeline/env
      - pipeline/evaluation
      - pipeline/teacher
      - pipeline/robot.py
      - pipeline/scene.py
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/hashing.py
      - assets/go2.xml
    params:
      - env
      - teacher
      - ablate.total_timesteps
      - ablate.eval_episodes
    outs:
      - data/ablate/${item.schedule}-ent${item.ent_coef}-seed${item.seed}
      - data/checkpoints/ablate/${item.schedule}-ent${item.ent_coef}-seed${item.seed}:
          persist: true
          cache: false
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
      - stages/report.py
      - stages/common.py
      - pipeline/reporting
      - pipeline/params
      - pipeline/teacher/ablation.py
      - pipeline/teacher/train.py
      - pipeline/files.py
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
    plots:
      - reports/ablation/curves:
          cache: false
          x: timesteps
          y: mean_return

plots:
  - teacher_return:
      title: Teacher mean episode return
      x: timesteps
      y:
        reports/teacher/training.csv: mean_return
  - teacher_speed_and_falls:
      title: Teacher forward velocity (m/s) and fall rate
      x: timesteps
      y:
        reports/teacher/training.csv: [forward_velocity, fall_rate]
  - teacher_curriculum:
      title: Teacher curriculum level distribution
      x: timesteps
      y:
        reports/teacher/training.csv: [level_flat, level_gentle_slopes, level_steep_slopes, level_hills_rough]
  - student_losses:
      title: Student action MSE to the teacher (train and held-out streams)
      x: epoch
      y:
        reports/student/training.csv: [train_action_mse, validation_action_mse]
  - student_finetune:
      title: Student PPO fine-tuning, falls per episode and distance walked (m)
      x: timesteps
      y:
        reports/student/finetune.csv: [fall_rate, distance]
  - teacher_optimization:
      title: Teacher learning rate, approx KL, explained variance
      x: timesteps
      y:
        reports/teacher/training.csv: [learning_rate, approx_kl, explained_variance]
