# Parameters of the pipeline, one section per stage. Every key left out takes the default documented in
# pipeline/params/ (run `quadrl params` to see them all). Change values here or with `dvc exp run -S key=value`.
terrain:
  seed: 0
  eval_seed: 1
env:
  num_envs: 64
teacher:
  seed: 0
  total_timesteps: 6000000
  ppo:
    learning_rate: 0.0005
    schedule: adaptive
    ent_coef: 0.01
