"""The update bound's FLOP count and bare gradient steps: exact layer arithmetic, and the steps train."""

import torch

from pipeline.runs.ppo_steps import fresh_policy, gradient_step
from pipeline.runs.update_bound import forward_macs_per_sample


def test_forward_macs_count_every_linear_layer():
    network = torch.nn.Sequential(torch.nn.Linear(10, 4), torch.nn.ELU(), torch.nn.Linear(4, 3))
    assert forward_macs_per_sample(network) == 10 * 4 + 4 * 3


def test_the_bare_gradient_steps_change_a_fresh_copy_and_not_the_model(tiny_params_file):
    from pipeline.env.vec_env import Go2VecEnv
    from pipeline.params import load_params
    from pipeline.teacher.algorithm import make_ppo
    from pipeline.terrain.store import generate_terrain_set

    params = load_params(tiny_params_file)
    env = Go2VecEnv(params.env, generate_terrain_set(params.terrain, "train"))
    model = make_ppo(env, params.teacher, 0)
    model.learn(total_timesteps=model.n_steps * env.num_envs)
    before = {name: value.clone() for name, value in model.policy.state_dict().items()}
    policy = fresh_policy(model)
    for batch in model.rollout_buffer.get(model.batch_size):
        gradient_step(policy, batch, 0.2, 0.01, 0.5, 1.0)
    after = model.policy.state_dict()
    assert all(torch.equal(before[name], after[name]) for name in before)
    assert any(not torch.equal(before[name], value) for name, value in policy.state_dict().items())
