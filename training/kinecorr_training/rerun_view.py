"""A rollout in the Rerun viewer, for people who would rather look than read: the robot's and the
reference person's graphs in 3D, X* as lines between matched nodes, and the reward terms, the
reward and d_C as time series, on a `step` timeline and a `sim_time` one. `kinecorr-play --rrd
FILE` saves a recording (open it with `rerun FILE`); `--rerun URL` streams to a running viewer
(start `rerun`, then pass its gRPC URL, e.g. rerun+http://127.0.0.1:9876/proxy), as
`kinecorr-train --rerun URL` does while training.

rerun-sdk is an optional dependency (`pip install "./training[rerun]"`); only the SDK runs here,
never the viewer, and nothing is sent anywhere but the file or the URL given.
"""

import numpy as np

ROBOT, PERSON, MATCH = (90, 90, 90), (52, 101, 164), (235, 190, 0)


def _segments(nodes: np.ndarray, edges) -> list:
    return [[nodes[a], nodes[b]] for a, b in edges]


class RerunView:
    """One recording: logs env `env` of inspections (`RemoteVecEnv.inspect()`), one call a step."""

    def __init__(self, rrd=None, connect: str | None = None, app_id: str = "kinecorr", env: int = 0):
        try:
            import rerun as rr
        except ImportError as e:
            raise SystemExit('the Rerun view needs rerun-sdk: pip install "./training[rerun]" (or rerun-sdk==0.46.1)') from e
        if rrd is None and connect is None:
            raise ValueError("RerunView needs an .rrd path to save to or a viewer URL to stream to")
        self.rr, self.env = rr, env
        self.rec = rr.RecordingStream(app_id)
        if rrd is not None:
            self.rec.save(str(rrd))
        if connect is not None:
            self.rec.connect_grpc(connect)
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    def log(self, step: int, dt: float, ins: dict, terms: dict | None = None, reward: float | None = None) -> None:
        """Env `env` of inspection `ins` at control step `step` (`dt` seconds each), with that
        step's reward terms ({name: value}) and reward where given."""
        rr, rec, e = self.rr, self.rec, self.env
        rec.set_time("step", sequence=step)
        rec.set_time("sim_time", duration=step * dt)
        robot, person = ins["robot_nodes"][e], ins["reference_nodes"][e]
        rec.log("world/robot", rr.LineStrips3D(_segments(robot, ins["robot_edges"]), colors=ROBOT, radii=0.012))
        rec.log("world/robot/joints", rr.Points3D(robot, colors=ROBOT, radii=0.02))
        rec.log("world/person", rr.LineStrips3D(_segments(person, ins["reference_edges"]), colors=PERSON, radii=0.008))
        rec.log("world/person/joints", rr.Points3D(person, colors=PERSON, radii=0.015))
        rec.log("world/correspondence", rr.LineStrips3D([[person[i], robot[a]] for i, a in ins["pairs"]], colors=MATCH, radii=0.003))
        rec.log("d_c", rr.Scalars(float(ins["d_c"][e])))
        for name, value in (terms or {}).items():
            rec.log(f"reward/{name}", rr.Scalars(float(value)))
        if reward is not None:
            rec.log("reward/total", rr.Scalars(float(reward)))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
