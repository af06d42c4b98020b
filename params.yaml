# Parameters of the pipeline, one section per stage. Every key left out takes the default documented in
# pipeline/params/ (run `quadrl params` to see them all). Change values here or with `dvc exp run -S key=value`.
terrain:
  seed: 0
  eval_seed: 1
