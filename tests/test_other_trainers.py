"""Other trainers, unchanged, on the env and on the vector env: Stable-Baselines3's PPO on
`gym.make("kinecorr/H1Imitation-v0")` (four envs in SB3's own DummyVecEnv, each a session on one
local server) and skrl's PPO on the gymnasium vector env `RemoteVecEnv` (four envs in one
session, through skrl's stock gymnasium wrapper). Each learns something measurable in a few
thousand steps: on a reward-shaping experiment whose reward is the action-rate term alone (falls
switched off, 1 s episodes), the episode return rises as the policy learns to hold its actions
steady."""

import numpy as np
import torch
import torch.nn as nn

import kinecorr_client
from conftest import ROOT
from kinecorr_client.envs import RemoteVecEnv

# Only the action-rate term, no falls: a return the policy can raise quickly and only by acting
# smoothly (ending an episode early cannot help it).
SHAPING = """
episode_length_s = 1.0
[reward.weights]
correspondence = 0.0
action_rate = 1.0
[termination]
min_base_height = -10.0
max_tilt = 10.0
"""


def test_stable_baselines3_ppo_trains_on_the_env_and_its_return_rises(kinecorr_bin):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    torch.set_num_threads(1)
    with kinecorr_client.LocalServer(cwd=str(ROOT)) as server:
        venv = make_vec_env(
            "kinecorr/H1Imitation-v0",
            n_envs=4,
            seed=0,
            env_kwargs={"endpoint": server.endpoint, "task_overrides": SHAPING},
        )
        try:
            # gamma 0.5: the shaped reward is about the last two actions, not the far future.
            model = PPO("MlpPolicy", venv, n_steps=128, batch_size=128, n_epochs=10, learning_rate=3e-3, gamma=0.5, seed=0, device="cpu")

            def mean_return():
                returns, _ = evaluate_policy(model, venv, n_eval_episodes=8, deterministic=False, return_episode_rewards=True)
                return float(np.mean(returns))

            before = mean_return()
            model.learn(total_timesteps=8192)
            after = mean_return()
        finally:
            venv.close()
    # From about -1,900 (19 joints, unit noise, 50 steps): -1,881 to -717 when measured
    # (2026-12-17), the action noise learned down from 1.0 to 0.54.
    assert after > 0.6 * before, (before, after)


def test_skrl_ppo_trains_on_the_vector_env_and_its_return_rises(kinecorr_bin, tmp_path):
    from skrl.agents.torch.base import ExperimentCfg
    from skrl.agents.torch.ppo import PPO
    from skrl.envs.wrappers.torch import wrap_env
    from skrl.memories.torch import RandomMemory
    from skrl.models.torch import DeterministicMixin, GaussianMixin, Model
    from skrl.trainers.torch import SequentialTrainer

    class Policy(GaussianMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            GaussianMixin.__init__(self)
            self.net = nn.Sequential(nn.Linear(self.num_observations, 64), nn.Tanh(), nn.Linear(64, self.num_actions))
            self.log_std = nn.Parameter(torch.zeros(self.num_actions))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {"log_std": self.log_std}

    class Value(DeterministicMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            DeterministicMixin.__init__(self)
            self.net = nn.Sequential(nn.Linear(self.num_observations, 64), nn.Tanh(), nn.Linear(64, 1))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {}

    torch.set_num_threads(1)
    torch.manual_seed(0)
    with kinecorr_client.LocalServer(cwd=str(ROOT)) as server:
        vec = RemoteVecEnv(num_envs=4, endpoint=server.endpoint, seed=0, task_overrides=SHAPING)
        env = wrap_env(vec, wrapper="gymnasium")
        spaces = (env.observation_space, env.action_space, env.device)
        models = {"policy": Policy(*spaces), "value": Value(*spaces)}
        agent = PPO(
            models=models,
            memory=RandomMemory(memory_size=32, num_envs=env.num_envs, device=env.device),
            observation_space=env.observation_space,
            action_space=env.action_space,
            device=env.device,
            cfg={
                "rollouts": 32,
                "learning_epochs": 10,
                "mini_batches": 1,
                "discount_factor": 0.5,
                "learning_rate": 3e-3,
                # Its logs and checkpoints (skrl writes ./runs by default) into the test's folder.
                "experiment": ExperimentCfg(directory=str(tmp_path), write_interval=0, checkpoint_interval=0),
            },
        )

        def mean_return():
            """Finished episodes' returns over 100 steps of the stochastic policy."""
            obs, _ = vec.reset(seed=123)
            running, returns = np.zeros(4), []
            with torch.no_grad():
                for _ in range(100):
                    actions, _ = models["policy"].act({"observations": torch.as_tensor(obs)})
                    obs, reward, terminated, truncated, _ = vec.step(actions.numpy())
                    running += reward
                    for k in np.flatnonzero(terminated | truncated):
                        returns.append(running[k])
                        running[k] = 0.0
            return float(np.mean(returns))

        try:
            before = mean_return()
            SequentialTrainer(
                env=env, agents=agent, cfg={"timesteps": 2048, "headless": True, "disable_progressbar": True, "close_environment_at_exit": False}
            ).train()
            after = mean_return()
        finally:
            vec.close()
    # -2,080 to -846 when measured (2026-12-17), the action noise learned down from 1.0 to 0.61.
    assert after > 0.6 * before, (before, after)
