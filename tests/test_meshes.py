"""A robot as packages ship it: collision meshes under `package://` names, found beside the URDF
or through `--package-path`, simulated as convex hulls; a mesh that is not there stops the server
with an error naming it and every place looked in."""

import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

from conftest import ROOT
from kinecorr_client import LocalServer
from kinecorr_client.envs import RemoteVecEnv
from kinecorr_client.server import free_port


def box_stl(size):
    h = [s / 2 for s in size]
    v = [[(h[k] if (i >> k) & 1 else -h[k]) for k in range(3)] for i in range(8)]
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    out = ["solid box"]
    for q in quads:
        for tri in ([q[0], q[1], q[2]], [q[0], q[2], q[3]]):
            out += ["facet normal 0 0 0", "outer loop", *[f"vertex {v[i][0]} {v[i][1]} {v[i][2]}" for i in tri], "endloop", "endfacet"]
    return "\n".join(out + ["endsolid box", ""])


def h1_package(root):
    """H1 with every box collision an STL mesh of package h1_pkg (others dropped):
    ROOT/h1_pkg/urdf/h1.urdf and ROOT/h1_pkg/meshes/*.stl."""
    tree = ET.parse(ROOT / "configs/robots/h1.urdf")
    (root / "h1_pkg/meshes").mkdir(parents=True)
    (root / "h1_pkg/urdf").mkdir()
    meshes = 0
    for link in tree.getroot().iter("link"):
        for k, c in enumerate(list(link.findall("collision"))):
            geometry = c.find("geometry")
            box = geometry.find("box")
            if box is None:
                link.remove(c)
                continue
            name = f"{link.get('name')}_{k}.stl"
            (root / "h1_pkg/meshes" / name).write_text(box_stl([float(x) for x in box.get("size").split()]))
            geometry.remove(box)
            ET.SubElement(geometry, "mesh", filename=f"package://h1_pkg/meshes/{name}")
            meshes += 1
    urdf = root / "h1_pkg/urdf/h1.urdf"
    tree.write(urdf)
    return urdf, meshes


def steps(endpoint):
    env = RemoteVecEnv(num_envs=2, endpoint=endpoint, seed=1)
    obs, _ = env.reset(seed=1)
    for _ in range(10):
        obs, reward, *_ = env.step(np.zeros((2, 19), np.float32))
    env.close()
    return obs, reward


def test_a_robot_with_mesh_collisions_is_served_from_its_package(kinecorr_bin, tmp_path):
    urdf, meshes = h1_package(tmp_path)
    assert meshes >= 2
    # The package found up the URDF's own folders.
    with LocalServer("--robot", str(urdf), cwd=str(tmp_path)) as server:
        obs, reward = steps(server.endpoint)
    assert np.isfinite(obs).all() and (reward > 0).all()
    # The URDF elsewhere (no folder above it holds the package): only --package-path leads to
    # the meshes.
    elsewhere = tempfile.mkdtemp(prefix="kinecorr-elsewhere-")
    try:
        moved = f"{elsewhere}/h1.urdf"
        shutil.copy(urdf, moved)
        r = subprocess.run([kinecorr_bin, "serve", "--listen", f"tcp/127.0.0.1:{free_port()}", "--robot", moved], capture_output=True, text=True, timeout=120)
        assert r.returncode == 1, r.stderr
        assert 'collision mesh "package://h1_pkg/meshes/' in r.stderr and "not found (looked for" in r.stderr, r.stderr
        assert f"{elsewhere}/h1_pkg/meshes/" in r.stderr and "--package-path" in r.stderr, r.stderr
        with LocalServer("--robot", moved, "--package-path", str(tmp_path), cwd=elsewhere) as server:
            obs, _ = steps(server.endpoint)
        assert np.isfinite(obs).all()
    finally:
        shutil.rmtree(elsewhere)
