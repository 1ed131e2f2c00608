"""An rsl-rl (rsl-rl-lib 5.5) environment over Kinecorr servers.

`RslRlVecEnv` implements rsl_rl's `VecEnv` contract: TensorDict observations with "policy" and
"critic" groups, `step` resetting finished envs itself, `extras["time_outs"]` for bootstrapping
on truncation, and per-term reward means in `extras["log"]` (logged as `Episode_Reward/<term>`).
"""

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from . import protocol
from .envs import RemoteVecEnv


class RslRlVecEnv(VecEnv):
    """`num_envs` H1 imitation envs on one or more servers (`endpoint`: a string or a list;
    `servers`: ids behind one router endpoint, or "discover")."""

    def __init__(
        self,
        num_envs: int,
        endpoint=None,
        seed: int = 0,
        task_overrides: str = "",
        device: str = "cpu",
        server_args: tuple = (),
        servers=None,
        reconnect_s: float = 30.0,
        no_room: str = "fail",
        tls=None,
    ):
        self.vec = RemoteVecEnv(
            num_envs=num_envs,
            endpoint=endpoint,
            seed=seed,
            task_overrides=task_overrides,
            server_args=server_args,
            servers=servers,
            reconnect_s=reconnect_s,
            no_room=no_room,
            tls=tls,
        )
        self.num_envs = num_envs
        self.num_actions = self.vec.single_action_space.shape[0]
        session = self.vec._remotes[0].session
        self.max_episode_length = int(session.info["episode_steps"])
        self.device = torch.device(device)
        self.cfg = {"num_envs": num_envs, "endpoint": endpoint, "seed": seed, "task_overrides": task_overrides}
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        self._obs = torch.as_tensor(np.concatenate([r.session.first_observation for r in self.vec._remotes]), device=self.device)
        self.term_names = self.vec.term_names
        # A live view (an object with `log(step, dt, inspection, terms, reward)`, e.g.
        # kinecorr_training.rerun_view.RerunView): env 0 every `view_every` steps.
        self.view, self.view_every, self._steps = None, 1, 0

    def _wrap(self, obs: torch.Tensor) -> TensorDict:
        return TensorDict({"policy": obs, "critic": obs}, batch_size=[self.num_envs], device=self.device)

    def get_observations(self) -> TensorDict:
        return self._wrap(self._obs)

    def step(self, actions: torch.Tensor):
        a = actions.detach().to("cpu", torch.float32).numpy()
        obs, reward, terminated, truncated, info = self.vec.step(a)
        self._obs = torch.as_tensor(obs, device=self.device)
        dones = terminated | truncated
        self.episode_length_buf += 1
        self.episode_length_buf[torch.as_tensor(dones, device=self.device)] = 0
        terms = info["terms"]
        extras = {
            "time_outs": torch.as_tensor(truncated, device=self.device),
            # Why each env ended early (protocol.TERMINATIONS codes) and where in the clip.
            "termination": np.asarray(info["termination"]),
            "phase": np.asarray(info["phase"]),
            "clip": np.asarray(info["clip"]),
            "terms": terms,
            "log": {f"Episode_Reward/{name}": float(terms[:, k].mean()) for k, name in enumerate(self.term_names)},
        }
        self._steps += 1
        if self.view is not None and self._steps % self.view_every == 0:
            self.view.log(self._steps, self.vec.control_dt, self.vec.inspect(), dict(zip(self.term_names, terms[0].tolist(), strict=True)), float(reward[0]))
        # Terminations by cause, per env-step (how often each ends an episode).
        cause = info["termination"]
        for code, name in protocol.TERMINATIONS.items():
            if code:
                extras["log"][f"Episode_Termination/{name}"] = float((cause == code).mean())
        return self._wrap(self._obs), torch.as_tensor(reward, device=self.device), torch.as_tensor(dones, device=self.device).long(), extras

    def close(self):
        self.vec.close()
