"""`quadrl bench`: the JSON holds every figure, every ratio and the settings (no timing assertions)."""

import json
import math
from pathlib import Path

from pipeline.params import load_params
from pipeline.runs.bench import DESCRIPTIONS, PHASES, RATIOS, BenchSettings, run


def test_bench_json_holds_every_key(tiny_params_file: Path, tmp_path: Path):
    path = tmp_path / "bench.json"
    tiny_params = load_params(tiny_params_file)
    # The teacher's PPO as params.yaml sets it: with the mirror loss, which needs the normalized environment
    ppo = tiny_params.teacher.ppo.model_copy(update={"mirror_weight": 1.0})
    tiny_params = tiny_params.model_copy(update={"teacher": tiny_params.teacher.model_copy(update={"ppo": ppo})})
    table = run(tiny_params, BenchSettings(num_envs=2, num_threads=1, seconds=0.05), path, log=lambda line: None)
    payload = json.loads(path.read_text())
    assert set(DESCRIPTIONS) | {"ppo_batched_vs_ceiling", "ratios", "iteration_profile_s", "update_bound",
                                                "update_threads_check", "physics_profile", "settings"} == set(payload)
    assert set(payload["ratios"]) == set(RATIOS)
    assert all(math.isfinite(payload[name]) and payload[name] > 0 for name in DESCRIPTIONS)
    assert payload["ppo_batched_vs_ceiling"] == payload["ppo_batched"] / payload["ceiling"]
    assert payload["settings"] == {"num_envs": 2, "num_threads": 1, "seconds": 0.05, "update_threads": 2}
    check = payload["update_threads_check"]
    assert check["threads"] == 2 and isinstance(check["repeatable"], bool)
    assert check["max_abs_difference_to_one_thread"] >= 0.0
    assert "bit-repeatable" in table or "NOT repeatable" in table
    physics = payload["physics_profile"]
    assert list(physics) == ["flat", "gentle_slopes", "steep_slopes", "hills_rough"]
    for row in physics.values():
        shares = [value for key, value in row.items() if key.endswith("_share")]
        assert len(shares) == 4 and all(0.0 <= share <= 1.0 for share in shares) and sum(shares) <= 1.0 + 1e-9
        assert 0.0 <= row["solver_iterations"] <= row["max_iterations"] and row["contacts"] >= 0.0
    assert "| collision |" in table
    assert set(payload["iteration_profile_s"]) == set(PHASES)
    assert all(seconds >= 0 for seconds in payload["iteration_profile_s"].values())
    assert "ppo_batched/ceiling" in table and "| update |" in table
    bound = payload["update_bound"]
    assert set(bound["bare_update_s"]) == set(bound["gflop_per_s"]) == {"1", "2"}
    fastest = min(bound["bare_update_s"].values())
    expected = 1.0 / (1.0 / payload["ceiling"] + fastest / bound["steps_per_iteration"])
    assert math.isclose(bound["ppo_bound"], expected) and 0.0 < bound["ppo_bound_vs_ceiling"] < 1.0
    assert 0.0 <= bound["sb3_overhead_share"] <= 1.0 and "bound / ceiling" in table
