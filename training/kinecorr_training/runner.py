"""The remote env, rsl-rl's OnPolicyRunner over it, checkpoints, and a training run: what
training, evaluation, sweeps and shipping share.
"""

import json
import pathlib

import torch

from kinecorr_client import KinecorrTimeout
from kinecorr_client.envs import ServerLost

from . import config


def runner_config(c: dict) -> dict:
    p, a = c["policy"], c["algorithm"]
    return {
        "num_steps_per_env": c["runner"]["num_steps_per_env"],
        "save_interval": c["runner"]["save_interval"],
        "logger": "tensorboard",
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {
            "class_name": "PPO",
            "optimizer": "adam",
            "use_clipped_value_loss": True,
            "schedule": "adaptive",
            "normalize_advantage_per_mini_batch": False,
            "rnd_cfg": None,
            "symmetry_cfg": None,
            **a,
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": p["hidden_dims"],
            "activation": p["activation"],
            "obs_normalization": p["obs_normalization"],
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": p["init_std"], "std_type": "scalar"},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": p["hidden_dims"], "activation": p["activation"], "obs_normalization": p["obs_normalization"]},
    }


def tls_of(e: dict):
    """The `Tls` of an [env] table's tls_ca, tls_cert, tls_key (all or none)."""
    from kinecorr_client import Tls

    files = [e["tls_ca"], e["tls_cert"], e["tls_key"]]
    if not any(files):
        return None
    if not all(files):
        raise SystemExit("env.tls_ca, env.tls_cert and env.tls_key go together: give all three for mutual TLS")
    try:
        return Tls(*(str(config.path(f)) for f in files))
    except ValueError as err:
        raise SystemExit(f"env: {err}") from err


def make_env(c: dict, num_envs: int | None = None, seed: int | None = None, endpoint=None):
    """The rsl-rl env of config `c` (a local server when no endpoint is configured or given)."""
    from kinecorr_client.envs import local_server_args
    from kinecorr_client.rsl_rl import RslRlVecEnv

    e = c["env"]
    endpoint = endpoint or e["endpoints"] or None
    servers = None
    if e["discover"]:
        if not isinstance(endpoint, str) and (endpoint is None or len(endpoint) != 1):
            raise SystemExit(f"env.discover needs exactly one endpoint (the router), not {endpoint}")
        endpoint, servers = (endpoint if isinstance(endpoint, str) else endpoint[0]), "discover"
    try:
        return RslRlVecEnv(
            num_envs or e["num_envs"],
            endpoint=endpoint,
            seed=e["seed"] if seed is None else seed,
            task_overrides=e["task_overrides"],
            device=c["runner"]["device"],
            server_args=local_server_args(
                robot=config.path(e["robot"]),
                # Another robot with no task config gets the built-in one with what its URDF
                # gives derived over it (H1's shipped file names H1's joints and feet).
                task_config=config.task_config(e),
                retarget_config=config.path(e["retarget_config"]),
            ),
            servers=servers,
            reconnect_s=e["reconnect_s"],
            no_room=e["no_room"],
            tls=tls_of(e),
        )
    except KinecorrTimeout as err:
        raise SystemExit(f"cannot reach the server at {endpoint}: {err}") from err
    except ValueError as err:
        raise SystemExit(f"env: {err}") from err


def make_runner(env, c: dict, log_dir=None):
    from rsl_rl.runners import OnPolicyRunner

    runner = OnPolicyRunner(env, runner_config(c), log_dir=None if log_dir is None else str(log_dir), device=c["runner"]["device"])
    threaded_update(runner.alg, c["runner"]["update_threads"])
    if log_dir is not None:
        from .timing import IterationClock

        IterationClock(runner, log_dir, c["runner"]["num_steps_per_env"], env.num_envs)
    return runner


def threaded_update(alg, threads: int) -> None:
    """The PPO update runs on `threads` torch threads, the rollout on one: the server steps the
    physics on the cores during a rollout and idles during the update (bench/train/run.sh)."""
    update = alg.update

    def update_on_threads(*args, **kwargs):
        before = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            return update(*args, **kwargs)
        finally:
            torch.set_num_threads(before)

    alg.update = update_on_threads


def load_checkpoint(runner, path) -> None:
    if not pathlib.Path(path).exists():
        raise SystemExit(f"checkpoint {path}: no such file")
    try:
        runner.load(str(path))
    except (RuntimeError, KeyError) as err:
        raise SystemExit(f"checkpoint {path} does not fit this observation/action layout or network ({err})") from err


def train(c: dict, log_dir, resume=None, endpoint=None, view=None, view_every: int = 1) -> pathlib.Path:
    """Trains `c["runner"]["max_iterations"]` iterations; returns the final checkpoint's path.
    `view` (a `rerun_view.RerunView`) gets env 0 every `view_every` env steps: a live view."""
    log_dir = pathlib.Path(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    (log_dir / "train_config.json").write_text(json.dumps(c, indent=1))
    env = make_env(c, endpoint=endpoint)
    env.view, env.view_every = view, max(1, view_every)
    try:
        runner = make_runner(env, c, log_dir)
        if resume:
            load_checkpoint(runner, resume)
        try:
            runner.learn(num_learning_iterations=c["runner"]["max_iterations"])
        except ServerLost as err:
            saved = log_dir / f"model_{runner.current_learning_iteration}.pt"
            runner.save(str(saved))
            raise SystemExit(f"training stopped at iteration {runner.current_learning_iteration}: {err}\nsaved {saved}; go on with --resume {saved}") from err
        final = log_dir / f"model_{runner.current_learning_iteration}.pt"
        runner.save(str(final))
        runner.export_policy_to_jit(str(log_dir))
        runner.export_policy_to_onnx(str(log_dir))
        print(f"trained {c['runner']['max_iterations']} iterations (to iteration {runner.current_learning_iteration}); logs and checkpoints in {log_dir}")
        return final
    finally:
        env.close()
