"""Where each training iteration's time goes: the runner's own calls timed by wrapping them, one
line per iteration in `timing.jsonl` beside the checkpoints and a short line on the console.

The parts: the env step (the server's physics, reward and observation, and the transport; the
first observations too),
policy inference, rollout storage, returns (GAE), the PPO update, logging (the writer's set-up
included) and checkpoints; the
iteration's wall time runs from the end of one iteration's log call to the end of the next, so
`other_s` (what no part covers: the runner's own bookkeeping) is what the breakdown leaves
unexplained, and the tests hold it under 5% of the wall time.
"""

import json
import pathlib
import time

PARTS = ("env_step_s", "inference_s", "storage_s", "returns_s", "update_s", "logging_s", "checkpoint_s")


class IterationClock:
    """Wraps a runner's calls and writes one breakdown per iteration."""

    def __init__(self, runner, log_dir, num_steps: int, num_envs: int):
        self.path = pathlib.Path(log_dir) / "timing.jsonl"
        self.spent = dict.fromkeys(PARTS, 0.0)
        self.steps = num_steps * num_envs
        self.start = None
        alg, logger = runner.alg, runner.logger
        alg.act = self._wrap("inference_s", alg.act)
        alg.process_env_step = self._wrap("storage_s", alg.process_env_step)
        alg.compute_returns = self._wrap("returns_s", alg.compute_returns)
        alg.update = self._wrap("update_s", alg.update)
        runner.env.step = self._wrap("env_step_s", runner.env.step)
        runner.env.get_observations = self._wrap("env_step_s", runner.env.get_observations)
        logger.init_logging_writer = self._wrap("logging_s", logger.init_logging_writer)
        logger.process_env_step = self._wrap("logging_s", logger.process_env_step)
        runner.save = self._wrap("checkpoint_s", runner.save)
        log = self._wrap("logging_s", logger.log)

        def log_and_record(*args, **kwargs):
            log(*args, **kwargs)
            self._record(kwargs.get("it"))

        logger.log = log_and_record
        learn = runner.learn

        def timed_learn(*args, **kwargs):
            self.start = time.perf_counter()
            self.spent = dict.fromkeys(PARTS, 0.0)
            return learn(*args, **kwargs)

        runner.learn = timed_learn

    def _wrap(self, part, fn):
        def timed(*args, **kwargs):
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.spent[part] += time.perf_counter() - t

        return timed

    def _record(self, it) -> None:
        now = time.perf_counter()
        wall = now - (self.start if self.start is not None else now)
        row = {"iteration": it, "wall_s": wall, **self.spent, "other_s": wall - sum(self.spent.values())}
        row["env_steps_per_second"] = self.steps / wall if wall > 0 else 0.0
        with self.path.open("a") as f:
            f.write(json.dumps(row) + "\n")
        s = self.spent
        rest = s["storage_s"] + s["returns_s"] + s["logging_s"] + s["checkpoint_s"]
        print(
            f"timing: iteration {it}: {wall:.2f} s = env step {s['env_step_s']:.2f} + update {s['update_s']:.2f}"
            f" + inference {s['inference_s']:.2f} + storage, returns, logs, checkpoints {rest:.2f}"
            f" + unexplained {row['other_s']:.2f} ({row['env_steps_per_second']:.0f} env-steps/s)",
            flush=True,
        )
        self.spent = dict.fromkeys(PARTS, 0.0)
        self.start = now
