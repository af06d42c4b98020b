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
  - teacher_optimization:
      title: Teacher learning rate, approx KL, explained variance
      x: timesteps
      y:
        reports/teacher/training.csv: [learning_rate, approx_kl, explained_variance]
