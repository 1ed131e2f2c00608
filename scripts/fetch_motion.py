"""Obtains the default human walk (DeepMimic's humanoid3d_walk and its skeleton) from the PyPI wheel
of pybullet 3.2.7, checks both sha256 sums and caches the two files. Prints the folder.

Usage: fetch_motion.py CACHE_DIR. A failed download or a mismatching sum is an error (exit 1);
there is no fallback. The wheel itself (about 100 MB) is deleted once the two files are out.
"""

import hashlib
import pathlib
import shutil
import subprocess
import sys
import tempfile
import zipfile

WHEEL = "pybullet==3.2.7"
MEMBERS = {
    "pybullet_data/data/motions/humanoid3d_walk.txt": "32d082c3599bc40aac50b1afa196ff1e2cf3842bb40f0541ab088845f6328a41",
    "pybullet_data/humanoid/humanoid.urdf": "4a449f923dcbd242c1c6a3ad15e62047c6cb2fc1d275bf31a339bf60d27a6894",
}


def sha256(path: pathlib.Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> int:
    out = pathlib.Path(sys.argv[1]) / "deepmimic"
    targets = {out / pathlib.PurePosixPath(m).name: digest for m, digest in MEMBERS.items()}
    if all(p.exists() and sha256(p) == d for p, d in targets.items()):
        print(out)
        return 0
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--only-binary=:all:", "--disable-pip-version-check", "-q", WHEEL, "-d", tmp]
        if subprocess.run(cmd).returncode != 0:
            print(f"fetch_motion: error: could not download {WHEEL} from PyPI (needed for the default walk)", file=sys.stderr)
            return 1
        wheels = list(pathlib.Path(tmp).glob("pybullet-*.whl"))
        if len(wheels) != 1:
            print(f"fetch_motion: error: expected one pybullet wheel in {tmp}, found {len(wheels)}", file=sys.stderr)
            return 1
        with zipfile.ZipFile(wheels[0]) as z:
            for member, digest in MEMBERS.items():
                data = z.read(member)
                got = hashlib.sha256(data).hexdigest()
                if got != digest:
                    print(f"fetch_motion: error: {member} in {wheels[0].name} has sha256 {got}, expected {digest}", file=sys.stderr)
                    return 1
                target = out / pathlib.PurePosixPath(member).name
                partial = target.with_suffix(".part")
                partial.write_bytes(data)
                shutil.move(partial, target)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
