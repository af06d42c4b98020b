"""Progress lines of the long stages: elapsed time, ETA and how much of the total is done."""

from pipeline.student.progress import progress_text


def test_progress_extrapolates_the_time_left_at_the_rate_so_far():
    assert progress_text(25, 100, 120.0) == "2.0 min, ETA 6.0 min"
    assert progress_text(100, 100, 600.0, "fine-tuning") == "10.0 min, fine-tuning ETA 0.0 min"
    assert progress_text(110, 100, 60.0) == "1.0 min, ETA 0.0 min"  # PPO rounds steps up to whole iterations
    assert progress_text(0, 100, 0.0, "imitation") == "0.0 min, imitation ETA ?"


def test_student_progress_line_shows_the_epoch_of_the_total_and_the_eta(capsys):
    from pipeline.runs.student import print_phase

    row = {"phase": "dagger_1", "epoch": 28, "samples": 70000, "train_action_mse": 0.1, "validation_action_mse": 0.05,
           "wall_time": 420.0}
    print_phase(row, 36)
    line = capsys.readouterr().out
    assert "dagger_1  epoch 28/36 |" in line and "7.0 min, imitation ETA 2.0 min" in line


def test_finetune_progress_line_shows_steps_of_the_total_and_the_eta(capsys):
    from types import SimpleNamespace

    from pipeline.student.finetune import FinetuneMonitor

    env = SimpleNamespace(get_attr=lambda name, indices: [[0.25, 0.25, 0.25, 0.25]])
    monitor = FinetuneMonitor(env, total_timesteps=1000, print_every=1)
    monitor.model = SimpleNamespace(num_timesteps=250, logger=SimpleNamespace(name_to_value={}))
    monitor._episodes = [{"fell": True, "distance": 3.0}, {"fell": False, "distance": 5.0}]
    monitor._on_rollout_end()
    line = capsys.readouterr().out
    assert "finetune       250/1000 steps ( 25%)" in line and "falls per episode 0.50" in line
    assert "fine-tuning ETA" in line
