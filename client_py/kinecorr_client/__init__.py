"""Thin Python client of the Kinecorr imitation server.

Importing it registers `kinecorr/H1Imitation-v0` with Gymnasium (`gym.make("kinecorr_client:kinecorr/H1Imitation-v0")` works too).
"""

import gymnasium as gym

from .client import KinecorrTimeout, Session, discover

# After the registration's imports: envs imports the modules above.
from .envs import ServerLost  # noqa: E402
from .protocol import KinecorrError, ProtocolError
from .server import LocalRouter, LocalServer

if "kinecorr/H1Imitation-v0" not in gym.registry:
    gym.register(
        id="kinecorr/H1Imitation-v0",
        entry_point="kinecorr_client.envs:H1ImitationEnv",
        vector_entry_point="kinecorr_client.envs:RemoteVecEnv",
    )

__all__ = ["KinecorrError", "ProtocolError", "KinecorrTimeout", "LocalRouter", "LocalServer", "ServerLost", "Session", "discover"]
