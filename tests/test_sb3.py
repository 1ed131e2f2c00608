"""A second trainer, unchanged: Stable-Baselines3's PPO on `gym.make("kinecorr/H1Imitation-v0")`
(four envs in SB3's own DummyVecEnv, each a session on one local server) learns something
measurable in a few thousand steps: on a reward-shaping experiment whose reward is the action-rate
term alone (falls switched off, 1 s episodes), the episode return rises as the policy learns to
hold its actions steady."""

import numpy as np
import torch

import kinecorr_client
from conftest import ROOT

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
