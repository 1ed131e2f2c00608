"""The train config: configs/train.toml's keys and types are the schema (every key of a user's
file is checked against it), and a user's file is merged over its values; and where the
repository's files are (the package reads configs/ from the checkout it runs in).
"""

import json
import os
import pathlib
import tomllib


def _root() -> pathlib.Path:
    """The Kinecorr checkout: KINECORR_ROOT, else the one this package sits in (an editable
    install or PYTHONPATH=training)."""
    root = pathlib.Path(os.environ.get("KINECORR_ROOT") or pathlib.Path(__file__).resolve().parents[2])
    if not (root / "configs/train.toml").exists():
        raise SystemExit(
            f"kinecorr_training: no configs/train.toml under {root}; install with `pip install -e ./training` from the repository or set KINECORR_ROOT"
        )
    return root


ROOT = _root()
TEMPLATE = tomllib.loads((ROOT / "configs/train.toml").read_text())
TASK_CONFIG = ROOT / "configs/h1_imitation.toml"
DEFAULT_OUT = pathlib.Path.home() / ".cache/kinecorr/out"


def path(value: str):
    """A config's file path: `~` expanded, relative ones from the checkout; None for empty."""
    if not value:
        return None
    p = pathlib.Path(value).expanduser()
    return p if p.is_absolute() else ROOT / p


def task_config(env: dict):
    """The task TOML a local server gets for `env` (a train config's [env]): its own, else the
    built-in H1 one for the built-in robot, else None (another robot's is derived from its URDF)."""
    return path(env.get("task_config", "")) or (None if env.get("robot") else TASK_CONFIG)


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
    out = over_template(raw)
    if out["runner"]["update_threads"] < 1:
        raise SystemExit(f"train config: runner.update_threads = {out['runner']['update_threads']}: expected at least 1")
    return out


def over_template(raw: dict) -> dict:
    """`raw`'s tables over configs/train.toml's values (a config saved before a key existed
    takes its default)."""
    out = {k: dict(v) for k, v in TEMPLATE.items()}
    for k, v in raw.items():
        out.setdefault(k, {}).update(v)
    return out


def config_for(checkpoint, config=None) -> dict:
    """The training config of `checkpoint`: `config` if given (train_config.json or a train
    TOML), else the train_config.json saved beside it."""
    if config is None:
        saved = pathlib.Path(checkpoint).parent / "train_config.json"
        if not saved.exists():
            raise SystemExit(f"no train_config.json next to {checkpoint}: pass --config")
        return over_template(json.loads(saved.read_text()))
    if str(config).endswith(".json"):
        return over_template(json.loads(pathlib.Path(config).read_text()))
    return load_config(config)
