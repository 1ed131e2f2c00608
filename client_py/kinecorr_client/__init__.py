"""Thin Python client of the Kinecorr imitation server.

Importing it registers `kinecorr/Imitation-v0` (any robot: `robot=`, `task_config=`,
`retarget_config=`, `motion=` name a local server's files) and `kinecorr/H1Imitation-v0` (its
default, Unitree H1) with Gymnasium (`gym.make("kinecorr_client:kinecorr/H1Imitation-v0")` works too).
"""

import gymnasium as gym

from .client import KinecorrTimeout, Session, Tls, discover

# After the registration's imports: envs imports the modules above.
from .envs import ServerLost  # noqa: E402
from .protocol import KinecorrError, ProtocolError
from .server import LocalRouter, LocalServer

for env_id in ("kinecorr/Imitation-v0", "kinecorr/H1Imitation-v0"):
    if env_id not in gym.registry:
        gym.register(id=env_id, entry_point="kinecorr_client.envs:ImitationEnv", vector_entry_point="kinecorr_client.envs:RemoteVecEnv")

__all__ = ["KinecorrError", "ProtocolError", "KinecorrTimeout", "LocalRouter", "LocalServer", "ServerLost", "Session", "Tls", "discover"]
