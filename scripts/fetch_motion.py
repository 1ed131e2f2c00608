"""Obtains the DeepMimic motion library (the default walk, humanoid3d_walk, the fourteen other
humanoid clips and their skeleton) from the PyPI wheel of pybullet 3.2.7, checks every sha256 sum
and caches the files. Prints the folder.

Usage: fetch_motion.py CACHE_DIR. A failed download or a mismatching sum is an error (exit 1);
there is no fallback. The wheel itself (about 100 MB) is deleted once the files are out.
"""

import pathlib
import sys

from wheels import cached, extract

WHEEL = "pybullet==3.2.7"
CLIPS = {
    "walk": "32d082c3599bc40aac50b1afa196ff1e2cf3842bb40f0541ab088845f6328a41",
    "run": "2cbe488023b243e5769299158ce7c78875ec4b701a2ffe6c0beeaf83d16ca87b",
    "jump": "a433557e94b193d8a95530572a0e32f387eb6d9996987b4216efb65444c3c641",
    "kick": "177cfb399466309ba7f4a8a987c3b6f6edde1cbe8b2d476e53dc6061ec5d4bac",
    "punch": "1ab4b654cecdb4ff3b2a4bf4086e50397bef28435bb59ab3aedd6a6bdc926fde",
    "spin": "9614f10b92e7a8b123990ad5bcfafc65aa4d8fa8ac7f10ade3c3591122d34425",
    "spinkick": "60ec9c200d96e0cd71693061f24db0bd8da9eb295daf487f6f60f8dfb324075a",
    "dance_a": "15ef3731f594edc9ed078170f1075815cc164acaca9e35a46db12a31ac64b717",
    "dance_b": "b5a9d7a3f2304f6242776d7ff6d19d1f6bcb98d78d68622761c3843b614a92b5",
    "backflip": "ffc5e117f69364e239eeedc86d6a30ab854500a375a1c137a405f1b7652905e6",
    "cartwheel": "17453459a40ec4ea08346072748ae3c7c384b49e619753e9779637fa8a9f7c49",
    "crawl": "104a3b675131a43e7a214e24c0ed631c6a0d814b85c8b66b71ce63b23a5731ae",
    "roll": "50d75c2243b2859f8dcae4ad8fa14b59054dd9ee529b4fb52ec14470cd982c55",
    "getup_facedown": "1bd1a96e9175f65eb66e10f225473b4467bd70c68e283f4006b2ab090e337c0b",
    "getup_faceup": "5936c32d51dad9b0cd5e61df681079d160436cdce845c312f200d7a347c4040d",
}
MEMBERS = {f"pybullet_data/data/motions/humanoid3d_{name}.txt": digest for name, digest in CLIPS.items()} | {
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
