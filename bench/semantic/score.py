"""Semantic benchmark of X*: the pairs of every morphology class (README.md), scored against the labels
in labels/ (README.md: right pairs / max(pairs made, pairs that could be right)), at rest through
`kinecorr match --json`, once as the files are, once name-blind (every joint and link renamed
j0.., k0.. and the URDF's elements shuffled; BVH joints renamed) and, for URDF people, turned about
the vertical (a fixed joint above the root; the worst of three turns). Prints a table; --json for one object.

Usage: score.py KINECORR_BIN DATA_DIR [--method limbs|tree|qap] [--classes C,D] [--robots A,B] [--humans A,B] [--pictures DIR] [--config FILE] [--json]
(--pictures DIR: a `kinecorr match --picture` PNG of every pair, named CLASS_EXPERT_LEARNER_METHOD.png.)
(--robots and --humans pick within the people class, which is then the only class unless --classes names others.)
DATA_DIR holds deepmimic/ (client_py/kinecorr_client/data.py) and robots/ (scripts/fetch_robots.py).
"calibrated" scores the X* after calibration to H1 (`kinecorr retarget`), which the reward uses.
"""

import json
import pathlib
import random
import re
import subprocess
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from collections import Counter

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def humans(data):
    return {
        "human24": (ROOT / "configs/robots/human24.urdf", []),
        "deepmimic": (data / "deepmimic/humanoid3d_walk.txt", []),
        "cmu_style": (HERE / "fixtures/cmu_style.bvh", ["--bvh-scale", "0.056444", "--bvh-tpose"]),
        "sfu_style": (HERE / "fixtures/sfu_style.bvh", ["--bvh-scale", "0.0254"]),
    }


def robots(data):
    out = {"h1": ROOT / "configs/robots/h1.urdf"}
    for name in ("jvrc1", "g1_29dof", "t1_29dof", "gr1t2"):
        out[name] = data / "robots" / f"{name}.urdf"
    return out


def described(data, names):
    return {n: data / "robots" / f"{n}.urdf" for n in names}


def all_pairs(d):
    names = list(d)
    return [(a, b) for k, a in enumerate(names) for b in names[k + 1 :]]


# The morphology classes (README.md): pairs (expert, learner), which are held out (named before
# any tuning, never tuned on) and whether the class is scored or only reported.
QUADRUPEDS = ("a1", "go1", "go2", "laikago", "anymal", "solo12", "hyq", "b1")
ARMS = ("panda", "ur3", "ur5", "ur10", "kinova", "xarm7", "z1", "so100", "anymal_kinova")
UPPER_BODIES = ("baxter", "pr2", "alex", "tiago_dual")
HELD = {"people": {"gr1t2"}, "humanoids": {"gr1t2"}, "quadrupeds": {"hyq", "b1"}, "arms": {"xarm7", "so100"}, "upper_body": {"tiago_dual"}}


def classes(data, only, pick_humans=None, pick_robots=None):
    hum, rob = humans(data), robots(data)
    hum = {k: v for k, v in hum.items() if pick_humans is None or k in pick_humans}
    rob = {k: v for k, v in rob.items() if pick_robots is None or k in pick_robots}
    people = [(h, r) for h in hum for r in rob]
    out = [
        ("people", people, {**hum, **rob}, True),
        ("humanoids", all_pairs(rob), rob, True),
        ("quadrupeds", all_pairs(described(data, QUADRUPEDS)), described(data, QUADRUPEDS), True),
        ("arms", all_pairs(described(data, ARMS)), described(data, ARMS), True),
        ("hands", [("allegro_left", "allegro_right")], described(data, ("allegro_left", "allegro_right")), True),
        (
            "upper_body",
            [(h, r) for h in ("human24", "deepmimic") for r in UPPER_BODIES],
            {**hum, **described(data, UPPER_BODIES)},
            True,
        ),
        ("person_quadruped", [("human24", q) for q in ("a1", "anymal")], {**hum, **described(data, ("a1", "anymal"))}, False),
    ]
    return [c for c in out if only is None or c[0] in only]


def labels(name):
    return tomllib.loads((HERE / "labels" / f"{name}.toml").read_text())


def in_graph(labelled, nodes):
    nodes = set(nodes)
    return {k: v for k, v in labelled.items() if k in nodes}


def score(pairs, la, lb):
    ca = Counter(v for v in la.values() if v != "none")
    cb = Counter(v for v in lb.values() if v != "none")
    could = sum(min(ca[k], cb[k]) for k in ca)
    right = sum(1 for a, b in pairs if la.get(a, "none") != "none" and la.get(a) == lb.get(b))
    return right / max(len(pairs), could, 1), right, len(pairs), could


def blind_urdf(path, out, seed):
    """Joints renamed j0.., links k0.., elements shuffled; returns {new name: old name}."""
    tree = ET.parse(path)
    robot = tree.getroot()
    rng = random.Random(seed)
    joints = [e for e in robot if e.tag == "joint"]
    links = [e for e in robot if e.tag == "link"]
    rename = {}
    for k, j in enumerate(rng.sample(joints, len(joints))):
        rename[("j", j.get("name"))] = f"j{k}"
    for k, link in enumerate(rng.sample(links, len(links))):
        rename[("l", link.get("name"))] = f"k{k}"
    for e in robot.iter():
        if e.tag == "joint" and ("j", e.get("name")) in rename:
            e.set("name", rename[("j", e.get("name"))])
        if e.tag == "link" and ("l", e.get("name")) in rename:
            e.set("name", rename[("l", e.get("name"))])
        if e.tag in ("parent", "child") and ("l", e.get("link")) in rename:
            e.set("link", rename[("l", e.get("link"))])
        if e.tag == "mimic" and ("j", e.get("joint")) in rename:
            e.set("joint", rename[("j", e.get("joint"))])
    kids = list(robot)
    for e in kids:
        robot.remove(e)
    rng.shuffle(kids)
    robot.extend(kids)
    tree.write(out)
    return {new: old for (_, old), new in rename.items()}


# Turns about the vertical applied to a URDF expert (one fixed joint above its root): where its
# graph says where forward is (a person's toes and knees, a biped's knee ranges), X* must not change.
TURNS = (1.5708, 3.14159, -2.0944)


def turned_urdf(path, out, yaw):
    """The description under a new massless root link, turned by `yaw` about the vertical."""
    tree = ET.parse(path)
    robot = tree.getroot()
    child = {e.find("child").get("link") for e in robot if e.tag == "joint"}
    root = next(e.get("name") for e in robot if e.tag == "link" and e.get("name") not in child)
    base = ET.SubElement(robot, "link", name="turn_base")
    joint = ET.SubElement(robot, "joint", name="turn", type="fixed")
    ET.SubElement(joint, "parent", link="turn_base")
    ET.SubElement(joint, "child", link=root)
    ET.SubElement(joint, "origin", xyz="0 0 0", rpy=f"0 0 {yaw}")
    del base
    tree.write(out)
    return {"turn_base": root}


def blind_bvh(path, out):
    text = path.read_text()
    names = re.findall(r"(?:ROOT|JOINT)\s+(\S+)", text)
    back = {}
    for k, n in enumerate(names):
        back[f"j{k}"] = n
    it = iter(range(len(names)))
    text = re.sub(r"(ROOT|JOINT)(\s+)(\S+)", lambda m: f"{m.group(1)}{m.group(2)}j{next(it)}", text)
    pathlib.Path(out).write_text(text)
    return back


# After calibration (the X* the retargeting and the reward use): each clip against H1 through
# `kinecorr retarget`, the shipped retarget.toml with the clip's leg joints and units.
CALIBRATED = {
    "deepmimic": ("deepmimic/humanoid3d_walk.txt", None, ""),
    "cmu_style": ("fixtures/cmu_style.bvh", ("LeftUpLeg", "LeftFoot"), "scale = 0.056444\ntpose_frame = true\n"),
    "sfu_style": ("fixtures/sfu_style.bvh", ("LeftUpLeg", "LeftFoot"), "scale = 0.0254\n"),
}


def calibrated(binary, data, hname, method, tmp):
    rel, leg, bvh = CALIBRATED[hname]
    motion = (data / rel) if hname == "deepmimic" else (HERE / rel)
    text = (ROOT / "configs/retarget.toml").read_text()
    text = text.replace("[calibration]\n", f'[correspondence]\nmethod = "{method}"\n\n[calibration]\n', 1)
    if leg:
        text = text.replace('human_leg = ["left_hip", "left_ankle"]', f'human_leg = ["{leg[0]}", "{leg[1]}"]')
    if bvh:
        text = text.split("\n[bvh]")[0] + "\n[bvh]\n" + bvh
    cfg = tmp / "retarget.toml"
    cfg.write_text(text)
    r = subprocess.run(
        [binary, "retarget", "--motion", str(motion), "--config", str(cfg), "--out", str(tmp / "t.json"), "--duration", "0.1", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if r.returncode != 0:
        raise RuntimeError(f"retarget {motion}: {r.stderr.strip()}")
    return [(p["expert"], p["learner"]) for p in json.loads(r.stdout)["pairs"]]


# `--config FILE`: correspondence settings (no `method` key) written after the method line of
# every match's configuration, to try other values on the whole benchmark.
EXTRA_CONFIG = ""


def match(binary, expert, learner, extra, method):
    cfg = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    cfg.write(f'method = "{method}"\n' + EXTRA_CONFIG)
    cfg.close()
    r = subprocess.run(
        [binary, "match", "--expert", str(expert), "--learner", str(learner), "--config", cfg.name, "--json", *extra],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if r.returncode != 0:
        raise RuntimeError(f"{expert} vs {learner}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def entry(d):
    return d if isinstance(d, tuple) else (d, [])


def blinded(path, tmp, tag, seed):
    """A renamed (and shuffled) copy and the map back; the DeepMimic loader reads joints by
    their names, so it stays as it is."""
    if path.suffix == ".urdf":
        return tmp / f"{tag}.urdf", blind_urdf(path, tmp / f"{tag}.urdf", seed=seed)
    if path.suffix == ".bvh":
        return tmp / f"{tag}.bvh", blind_bvh(path, tmp / f"{tag}.bvh")
    return path, {}


def row(binary, data, cls, hname, hd, rname, rd, method, tmp, seed, pictures=None):
    (hpath, hextra), (rpath, rextra) = entry(hd), entry(rd)
    extra = hextra or rextra
    la, lb = labels(hname), labels(rname)
    picture = ["--picture", str(pictures / f"{cls}_{hname}_{rname}_{method}.png")] if pictures else []
    m = match(binary, hpath, rpath, [*extra, *picture], method)
    # Labels score the graph's nodes only: a label file may name a frame the graph rule folds
    # into its link (a massless foot contact point), which no matcher can pair.
    la = in_graph(la, [p["expert"] for p in m["pairs"]] + m["unmatched_expert"])
    lb = in_graph(lb, [p["learner"] for p in m["pairs"]] + m["unmatched_learner"])
    s, right, made, could = score([(p["expert"], p["learner"]) for p in m["pairs"]], la, lb)
    # Name-blind: renamed (and shuffled) copies, scored through the maps back.
    hb, back_h = blinded(hpath, tmp, "h", 100 + seed)
    rb, back_r = blinded(rpath, tmp, "r", seed)
    mb = match(binary, hb, rb, extra, method)
    pb = [(back_h.get(p["expert"], p["expert"]), back_r.get(p["learner"], p["learner"])) for p in mb["pairs"]]
    sb = score(pb, la, lb)[0]
    cal = score(calibrated(binary, data, hname, method, tmp), la, lb)[0] if cls == "people" and rname == "h1" and hname in CALIBRATED else None
    turned = None
    if hpath.suffix == ".urdf":
        # The worst over the turns of the expert: equal to `score` when turning changes nothing.
        turned = 1.0
        for yaw in TURNS:
            back_t = turned_urdf(hpath, tmp / "t.urdf", yaw)
            mt = match(binary, tmp / "t.urdf", rpath, extra, method)
            pt = [(back_t.get(p["expert"], p["expert"]), p["learner"]) for p in mt["pairs"]]
            turned = min(turned, score(pt, la, lb)[0])
    held = bool(HELD.get(cls, set()) & {hname, rname})
    return dict(
        cls=cls,
        human=hname,
        robot=rname,
        score=s,
        right=right,
        made=made,
        could=could,
        blind=sb,
        turned=turned,
        calibrated=cal,
        held_out=held,
        confidence=m.get("confidence"),
        pairs=[(p["expert"], p["learner"]) for p in m["pairs"]],
    )


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def summarise(method, rows, scored):
    out = dict(method=method, classes={})
    for cls in dict.fromkeys(r["cls"] for r in rows):
        rs = [r for r in rows if r["cls"] == cls]
        tuned = [r["score"] for r in rs if not r["held_out"]]
        held = [r["score"] for r in rs if r["held_out"]]
        out["classes"][cls] = dict(
            scored=scored[cls],
            pairs=len(rs),
            mean=mean(tuned),
            worst=min(tuned, default=float("nan")),
            held_out_mean=mean(held),
            held_out_worst=min(held, default=float("nan")),
            name_blind_equal=all(abs(r["score"] - r["blind"]) < 1e-12 for r in rs),
            turned_equal=all(abs(r["score"] - r["turned"]) < 1e-12 for r in rs if r["turned"] is not None),
        )
    people = [r for r in rows if r["cls"] == "people"]
    reward = [r["score"] for r in people if r["robot"] == "h1" and r["human"] in ("human24", "deepmimic")]
    out["reward_pairs_worst"] = min(reward, default=float("nan"))
    out["calibrated_worst"] = min([r["calibrated"] for r in people if r["calibrated"] is not None], default=float("nan"))
    return out


def main():
    args = sys.argv[1:]
    as_json = "--json" in args
    method = args[args.index("--method") + 1] if "--method" in args else "limbs"
    global EXTRA_CONFIG
    EXTRA_CONFIG = pathlib.Path(args[args.index("--config") + 1]).read_text() if "--config" in args else ""
    only = args[args.index("--classes") + 1].split(",") if "--classes" in args else None
    pick = {f: args[args.index(f) + 1].split(",") if f in args else None for f in ("--humans", "--robots")}
    if only is None and any(pick.values()):
        only = ["people"]  # --humans / --robots pick within the people class
    binary, data = args[0], pathlib.Path(args[1])
    pictures = pathlib.Path(args[args.index("--pictures") + 1]) if "--pictures" in args else None
    if pictures:
        pictures.mkdir(parents=True, exist_ok=True)
    rows, scored = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for cls, pairs, desc, is_scored in classes(data, only, pick["--humans"], pick["--robots"]):
            scored[cls] = is_scored
            for hname, rname in pairs:
                rows.append(row(binary, data, cls, hname, desc[hname], rname, desc[rname], method, tmp, seed=len(rows), pictures=pictures))
    summary = summarise(method, rows, scored)
    if as_json:
        print(json.dumps(dict(rows=rows, summary=summary)))
        return
    print(
        f"method {method}: score = right / max(made, could); blind: renamed and shuffled; turned: the expert turned about the vertical (worst of {len(TURNS)})"
    )
    for cls, c in summary["classes"].items():
        print(f"\n[{cls}]{'' if c['scored'] else ' (reported, not scored)'}")
        print(f"{'expert':<13} {'learner':<13} {'score':>6} {'right':>5} {'made':>4} {'could':>5} {'blind':>6} {'turned':>6} {'calibrated':>10} {'conf':>5}")
        for r in (r for r in rows if r["cls"] == cls):
            tag = "  (held out)" if r["held_out"] else ""
            cal = f"{100 * r['calibrated']:>9.1f}%" if r["calibrated"] is not None else f"{'-':>10}"
            turned = f"{100 * r['turned']:>5.1f}%" if r["turned"] is not None else f"{'-':>6}"
            conf = f"{r['confidence']:>5.2f}" if r["confidence"] is not None else f"{'-':>5}"
            print(
                f"{r['human']:<13} {r['robot']:<13} {100 * r['score']:>5.1f}% {r['right']:>5} {r['made']:>4} {r['could']:>5} {100 * r['blind']:>5.1f}% {turned} {cal} {conf}{tag}"
            )
        print(
            f"{cls}: mean {100 * c['mean']:.1f}%, worst {100 * c['worst']:.1f}% (held out: mean {100 * c['held_out_mean']:.1f}%, worst {100 * c['held_out_worst']:.1f}%); "
            f"name-blind identical: {c['name_blind_equal']}; turned identical: {c['turned_equal']}"
        )
    print(
        f"\nreward pairs (human24, deepmimic vs h1) worst {100 * summary['reward_pairs_worst']:.1f}%; after calibration to H1 worst {100 * summary['calibrated_worst']:.1f}%"
    )


if __name__ == "__main__":
    main()
