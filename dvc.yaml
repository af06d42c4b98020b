# The pipeline. Each stage is one `quadrl` command; deps list the library modules it imports, params its
# whole params.yaml section. Reports (text and images) are committed to git (cache: false); data, models
# and Rerun recordings live in the DVC cache.
stages:
  terrain:
    cmd: quadrl terrain --params params.yaml --out data/terrain --previews reports/terrain --recording data/recordings/terrain.rrd
    deps:
      - stages/terrain.py
      - stages/common.py
      - pipeline/params
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/viz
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
      - pipeline/params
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
    cmd: quadrl student --params params.yaml --rollouts data/rollouts --teacher data/teacher --terrain data/terrain --out data/student --log reports/student/training.csv --metrics reports/student/metrics.json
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
    outs:
      - data/student
    metrics:
      - reports/student/metrics.json:
          cache: false
    plots:
      - reports/student/training.csv:
          cache: false
          x: epoch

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
  - teacher_optimization:
      title: Teacher learning rate, approx KL, explained variance
      x: timesteps
      y:
        reports/teacher/training.csv: [learning_rate, approx_kl, explained_variance]
