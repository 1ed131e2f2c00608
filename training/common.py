"""What training, evaluation, sweeps and shipping share: the train config (every key checked
against configs/train.toml), the remote env, the rsl-rl runner and checkpoints. The scripts
(train.py, play.py, sweep.py, ship.py) import this; none imports another for these.
"""

import pathlib
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "client_py"))

from kinecorr_client import KinecorrTimeout  # noqa: E402

TEMPLATE = tomllib.loads((ROOT / "configs/train.toml").read_text())
TASK_CONFIG = ROOT / "configs/h1_imitation.toml"
DEFAULT_OUT = pathlib.Path.home() / ".cache/kinecorr/out"


def check(cfg: dict, template: dict = TEMPLATE, where: str = "") -> None:
    """Unknown keys and wrong types are errors that name the key."""
    for key, value in cfg.items():
        name = f"{where}{key}"
        if key not in template:
            raise SystemExit(f"train config: unknown key {name!r}; expected one of {sorted(template)}")
        expected = template[key]
        if isinstance(expected, dict):
            if not isinstance(value, dict):
                raise SystemExit(f"train config: {name} must be a table")
            check(value, expected, name + ".")
        elif isinstance(expected, float) and isinstance(value, int) and not isinstance(value, bool):
            continue
        elif type(value) is not type(expected):
            raise SystemExit(f"train config: {name} = {value!r}: expected a {type(expected).__name__}")


def load_config(path) -> dict:
    """The checked config at `path` over configs/train.toml's values."""
    path = pathlib.Path(path)
    if not path.exists():
        raise SystemExit(f"train config {path}: no such file")
    raw = tomllib.loads(path.read_text())
    check(raw)
    out = {k: dict(v) for k, v in TEMPLATE.items()}
    for k, v in raw.items():
        out[k].update(v)
    return out


def runner_config(c: dict) -> dict:
    p, a = c["policy"], c["algorithm"]
    return {
        "num_steps_per_env": c["runner"]["num_steps_per_env"],
        "save_interval": c["runner"]["save_interval"],
        "logger": "tensorboard",
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {"class_name": "PPO", "optimizer": "adam", "use_clipped_value_loss": True, "schedule": "adaptive",
                      "normalize_advantage_per_mini_batch": False, "rnd_cfg": None, "symmetry_cfg": None, **a},
        "actor": {"class_name": "MLPModel", "hidden_dims": p["hidden_dims"], "activation": p["activation"], "obs_normalization": p["obs_normalization"],
                  "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": p["init_std"], "std_type": "scalar"}},
        "critic": {"class_name": "MLPModel", "hidden_dims": p["hidden_dims"], "activation": p["activation"], "obs_normalization": p["obs_normalization"]},
    }


def make_env(c: dict, num_envs: int | None = None, seed: int | None = None, endpoint=None):
    """The rsl-rl env of config `c` (a local server when no endpoint is configured or given)."""
    from kinecorr_client.rsl_rl import RslRlVecEnv

    e = c["env"]
    endpoint = endpoint or e["endpoints"] or None
    servers = None
    if e["discover"]:
        if not isinstance(endpoint, str) and (endpoint is None or len(endpoint) != 1):
            raise SystemExit(f"env.discover needs exactly one endpoint (the router), not {endpoint}")
        endpoint, servers = (endpoint if isinstance(endpoint, str) else endpoint[0]), "discover"
    try:
        return RslRlVecEnv(num_envs or e["num_envs"], endpoint=endpoint, seed=e["seed"] if seed is None else seed, task_overrides=e["task_overrides"],
                           device=c["runner"]["device"], server_args=("--config", str(TASK_CONFIG)), servers=servers)
    except KinecorrTimeout as err:
        raise SystemExit(f"cannot reach the server at {endpoint}: {err}")
    except ValueError as err:
        raise SystemExit(f"env: {err}")


def make_runner(env, c: dict, log_dir=None):
    from rsl_rl.runners import OnPolicyRunner

    return OnPolicyRunner(env, runner_config(c), log_dir=None if log_dir is None else str(log_dir), device=c["runner"]["device"])


def load_checkpoint(runner, path) -> None:
    if not pathlib.Path(path).exists():
        raise SystemExit(f"checkpoint {path}: no such file")
    try:
        runner.load(str(path))
    except (RuntimeError, KeyError) as err:
        raise SystemExit(f"checkpoint {path} does not fit this observation/action layout or network ({err})")
