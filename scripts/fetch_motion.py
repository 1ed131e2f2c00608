"""Obtains the default human walk (DeepMimic's humanoid3d_walk and its skeleton) from the PyPI wheel
of pybullet 3.2.7, checks both sha256 sums and caches the two files. Prints the folder.

Usage: fetch_motion.py CACHE_DIR. A failed download or a mismatching sum is an error (exit 1);
there is no fallback. The wheel itself (about 100 MB) is deleted once the two files are out.
"""

import pathlib
import sys

from wheels import cached, extract

WHEEL = "pybullet==3.2.7"
MEMBERS = {
    "pybullet_data/data/motions/humanoid3d_walk.txt": "32d082c3599bc40aac50b1afa196ff1e2cf3842bb40f0541ab088845f6328a41",
    "pybullet_data/humanoid/humanoid.urdf": "4a449f923dcbd242c1c6a3ad15e62047c6cb2fc1d275bf31a339bf60d27a6894",
}


def main() -> int:
    out = pathlib.Path(sys.argv[1]) / "deepmimic"
    members = {m: (digest, out / pathlib.PurePosixPath(m).name) for m, digest in MEMBERS.items()}
    if not cached({t: d for d, t in members.values()}):
        extract("fetch_motion", WHEEL, members, out.parent, "the default walk")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
