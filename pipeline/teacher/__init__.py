"""PPO teacher: the algorithm with its learning-rate schedules, training loop, checkpoints and logs."""
