"""The rsl-rl adapter against the real server: the VecEnv contract, time-outs, per-term logs, and
one real PPO iteration of rsl-rl's OnPolicyRunner with torch."""

import pytest
import torch

from conftest import ROOT
from kinecorr_client import LocalServer
from kinecorr_client.rsl_rl import RslRlVecEnv

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def server(kinecorr_bin):
    with LocalServer(cwd=str(ROOT)) as s:
        yield s


def test_the_vecenv_contract(server):
    env = RslRlVecEnv(3, endpoint=server.endpoint, seed=1, task_overrides="episode_length_s = 0.1\n[termination]\nmin_base_height = 0.05\nmax_tilt = 3.0\n")
    assert (env.num_envs, env.num_actions, env.max_episode_length) == (3, 19, 5)
    obs = env.get_observations()
    assert set(obs.keys()) == {"policy", "critic"} and obs["policy"].shape == (3, 141) and obs["policy"].dtype == torch.float32
    for _ in range(5):
        obs, reward, dones, extras = env.step(torch.zeros(3, 19))
        assert reward.shape == (3,) and reward.dtype == torch.float32 and dones.shape == (3,)
        assert set(extras["log"]) == {f"Episode_Reward/{t}" for t in ("correspondence", "alive", "action_rate", "torque", "joint_limit")} | {
            f"Episode_Termination/{c}" for c in ("height", "tilt", "tracking", "physics")
        }
        assert extras["termination"].shape == (3,) and not extras["termination"].any(), "nothing falls with these limits"
    # The 5th step reaches the episode length: truncated, so a time-out the runner bootstraps.
    assert extras["time_outs"].all() and dones.all()
    assert (env.episode_length_buf == 0).all()
    env.close()


def test_one_ppo_iteration_of_rsl_rl_runs_and_saves(server, tmp_path):
    from rsl_rl.runners import OnPolicyRunner

    env = RslRlVecEnv(2, endpoint=server.endpoint, seed=2)
    cfg = {
        "num_steps_per_env": 8,
        "save_interval": 1,
        "logger": "tensorboard",
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": 1,
            "num_mini_batches": 1,
            "clip_param": 0.2,
            "gamma": 0.99,
            "lam": 0.95,
            "value_loss_coef": 1.0,
            "entropy_coef": 0.005,
            "learning_rate": 1e-3,
            "max_grad_norm": 1.0,
            "optimizer": "adam",
            "use_clipped_value_loss": True,
            "schedule": "adaptive",
            "desired_kl": 0.01,
            "normalize_advantage_per_mini_batch": False,
            "rnd_cfg": None,
            "symmetry_cfg": None,
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": [32, 32],
            "activation": "elu",
            "obs_normalization": True,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [32, 32], "activation": "elu", "obs_normalization": True},
    }
    runner = OnPolicyRunner(env, cfg, log_dir=str(tmp_path), device="cpu")
    runner.learn(num_learning_iterations=1)
    saved = list(tmp_path.glob("model_*.pt"))
    assert saved, "a checkpoint was written"
    policy = runner.get_inference_policy(device="cpu")
    action = policy(env.get_observations())
    assert action.shape == (2, 19) and torch.isfinite(action).all()
    env.close()
