"""`kinecorr match` and `kinecorr graph` end to end: the real binary on the project's descriptions."""

import json

from conftest import ROOT

H1 = "configs/robots/h1.urdf"
HUMAN = "configs/robots/human24.urdf"


def match_json(run, *extra):
    out = run("match", "--expert", HUMAN, "--learner", H1, "--json", *extra)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_json_report_has_the_documented_shape(run):
    report = match_json(run)
    assert set(report) == {"pairs", "unmatched_expert", "unmatched_learner", "method", "notes", "confidence", "objective", "d_c"}
    assert report["method"] == "limbs"
    # Every chain node of the smaller body found a close partner: no low-confidence warning.
    assert 0.5 < report["confidence"] <= 1.0 and not any(n.startswith("low confidence") for n in report["notes"])
    # The Figure-1 pair body part to body part: no forced pairs, so the person's neck, head,
    # feet, wrists and hands (H1 has none) and H1's second and third hip and shoulder joints
    # stay unmatched; each node is in at most one pair, and every node is matched or listed.
    pairs = {(p["expert"], p["learner"]) for p in report["pairs"]}
    assert ("pelvis", "pelvis") in pairs and ("left_knee", "left_knee_joint") in pairs and ("right_elbow", "right_elbow_joint") in pairs
    assert {"neck", "head", "left_wrist", "right_hand"} <= set(report["unmatched_expert"])
    # Each unmatched node with its reason.
    assert any(n.startswith("expert: no counterpart on the same chain") and "left_wrist" in n for n in report["notes"]), report["notes"]
    experts = [p["expert"] for p in report["pairs"]]
    learners = [p["learner"] for p in report["pairs"]]
    assert len(set(experts)) == len(experts) == 14 and len(set(learners)) == 14
    assert len(experts) + len(report["unmatched_expert"]) == 24 and len(learners) + len(report["unmatched_learner"]) == 20
    assert all(set(p) == {"expert", "learner", "distance"} for p in report["pairs"])
    assert abs(sum(p["distance"] for p in report["pairs"]) - report["d_c"]) < 1e-9
    assert report["objective"] > 0


def test_the_papers_qap_stays_available_and_matches_every_node_of_the_smaller_graph(run, tmp_path):
    cfg = tmp_path / "qap.toml"
    cfg.write_text('method = "qap"\n')
    r = run("match", "--expert", "configs/robots/human24.urdf", "--learner", "configs/robots/h1.urdf", "--config", str(cfg), "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["method"] == "qap" and len(report["pairs"]) == 20 and report["unmatched_learner"] == []
    assert report["confidence"] is None


def test_knees_and_ankles_match_their_own_side(run):
    pairs = {p["expert"]: p["learner"] for p in match_json(run)["pairs"]}
    for side in ("left", "right"):
        assert pairs[f"{side}_knee"] == f"{side}_knee_joint"
        assert pairs[f"{side}_ankle"] == f"{side}_ankle_joint"
        assert pairs[f"{side}_elbow"] == f"{side}_elbow_joint"


def test_identical_descriptions_give_identity_and_zero_divergence(run):
    out = run("match", "--expert", H1, "--learner", H1, "--json")
    report = json.loads(out.stdout)
    assert all(p["expert"] == p["learner"] for p in report["pairs"])
    assert report["d_c"] == 0.0
    # The root node takes the root link's name.
    assert {"expert": "pelvis", "learner": "pelvis", "distance": 0.0} in report["pairs"]


def test_table_output_names_the_pair_and_the_divergence(run):
    out = run("match", "--expert", HUMAN, "--learner", H1)
    assert out.returncode == 0, out.stderr
    assert "d_C = tr(X* D^T)" in out.stdout
    assert "unmatched expert nodes" in out.stdout


def test_graph_command_lists_nodes_and_edges(run):
    out = run("graph", H1, "--json")
    g = json.loads(out.stdout)
    assert len(g["nodes"]) == 20 and len(g["edges"]) == 19
    assert g["nodes"][0]["name"] == "pelvis"


def check_fails(out, *fragments):
    assert out.returncode != 0
    for f in fragments:
        assert f in out.stderr, out.stderr


def test_unreadable_file(run):
    check_fails(run("match", "--expert", "nope.urdf", "--learner", H1), "cannot read nope.urdf")


def test_malformed_urdf(run, tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    check_fails(run("match", "--expert", str(bad), "--learner", H1), "malformed URDF", "bad.urdf")


def test_graph_with_no_nodes(run, tmp_path):
    empty = tmp_path / "empty.urdf"
    empty.write_text("<robot name='empty'></robot>")
    check_fails(run("match", "--expert", H1, "--learner", str(empty)), "has no nodes")


def test_unknown_config_key(run, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[affinity]\nsigma_vv = 0.1\n")
    check_fails(run("match", "--expert", HUMAN, "--learner", H1, "--config", str(cfg)), "unknown field `sigma_vv`", "c.toml")


def test_non_positive_sigma(run, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[affinity]\nsigma_e = -0.5\n")
    check_fails(run("match", "--expert", HUMAN, "--learner", H1, "--config", str(cfg)), "affinity.sigma_e = -0.5", "expected a finite value > 0")


def test_missing_argument_is_a_usage_error(run):
    out = run("match", "--expert", HUMAN)
    assert out.returncode == 2
    assert "--learner" in out.stderr


def test_shipped_config_is_accepted(run):
    assert (ROOT / "configs/correspondence.toml").exists()
    report = match_json(run, "--config", "configs/correspondence.toml")
    assert report == match_json(run)


def turned_urdf(src, out, yaw):
    """The description under a new root link, turned by `yaw` about the vertical (one fixed
    joint above its root), as a user's robot whose base frame faces another way."""
    text = (ROOT / src).read_text()
    root = text.split("<link name=")[1].split('"')[1]
    above = (
        f'<link name="turn_base"/><joint name="turn" type="fixed"><parent link="turn_base"/><child link="{root}"/><origin xyz="0 0 0" rpy="0 0 {yaw}"/></joint>'
    )
    start = text.index("<robot")
    end = text.index(">", start) + 1
    out.write_text(text[:end] + above + text[end:])
    return out


def test_a_person_or_robot_turned_about_the_vertical_matches_as_unturned(run, tmp_path):
    base = {(p["expert"], p["learner"]) for p in match_json(run)["pairs"]}
    for k, yaw in enumerate([1.5708, 3.14159, -2.2]):
        person = turned_urdf(HUMAN, tmp_path / f"person{k}.urdf", yaw)
        # H1 stands straight-legged on its ankles: its knee ranges (folding the shin back) say
        # where its front is, so it is turned any way too.
        robot = turned_urdf(H1, tmp_path / f"robot{k}.urdf", -yaw)
        for expert, learner in [(person, H1), (HUMAN, robot), (person, robot)]:
            r = run("match", "--expert", str(expert), "--learner", str(learner), "--json")
            assert r.returncode == 0, r.stderr
            # The massless turn_base folds into the root node, which takes its name.
            root = {"turn_base": "pelvis"}
            got = {(root.get(p["expert"], p["expert"]), root.get(p["learner"], p["learner"])) for p in json.loads(r.stdout)["pairs"]}
            assert got == base, (yaw, expert, learner, got ^ base)


def test_a_graph_it_cannot_place_is_an_error_naming_it(run, tmp_path):
    one = tmp_path / "one.urdf"
    one.write_text('<robot name="lone"><link name="base"/></robot>')
    r = run("match", "--expert", HUMAN, "--learner", str(one))
    assert r.returncode == 1
    assert "kinecorr: error: learner graph cannot be matched: 1 node (its root alone); expected one connected tree" in r.stderr, r.stderr


def test_the_picture_draws_every_node_each_pair_in_one_colour_and_labels_apart(run, tmp_path):
    import xml.etree.ElementTree as ET

    ns = "{http://www.w3.org/2000/svg}"
    person = turned_urdf(HUMAN, tmp_path / "person.urdf", 3.14159)
    svg = tmp_path / "xstar.svg"
    r = run("match", "--expert", str(person), "--learner", H1, "--json", "--picture", str(svg))
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    root = ET.parse(svg).getroot()
    circles = root.findall(f"{ns}circle")
    # Every node of both bodies in both views (front, side): 24 + 20 nodes, twice.
    assert len(circles) == 2 * (24 + 20)
    matched = [c for c in circles if c.get("class") == "matched"]
    assert len(matched) == 4 * len(report["pairs"])
    assert sum(c.get("class") == "unmatched" for c in circles) == 2 * (len(report["unmatched_expert"]) + len(report["unmatched_learner"]))
    # One colour per pair number, and a different one for each pair.
    colour = {}
    for c in matched:
        colour.setdefault(c.get("data-pair"), set()).add(c.get("fill"))
    assert all(len(v) == 1 for v in colour.values()) and len({next(iter(v)) for v in colour.values()}) == len(report["pairs"])
    # The person turned half a turn is drawn front-on all the same: its left hip (a pair's first
    # node) on the viewer's right of its pelvis in the front view.
    texts = [t.text for t in root.findall(f"{ns}text")]
    assert any(t.endswith(" left_hip") for t in texts) and any(t.endswith(" right_hip") for t in texts)
    by_pair = {p["expert"]: k for k, p in enumerate(report["pairs"])}
    # The expert's front view is drawn first, its matched nodes after its unmatched ones.
    x = {int(c.get("data-pair")): float(c.get("cx")) for c in matched[: len(report["pairs"])]}
    # (The massless turn_base folds into the pelvis node, which takes its name.)
    assert x[by_pair["left_hip"]] > x[by_pair["turn_base"]] > x[by_pair["right_hip"]]
    # No two labels overlap (boxes as the writer sizes them: 6 px a character, 12 px high).
    boxes = []
    for t in root.findall(f"{ns}text"):
        if t.get("font-size") == "10":
            x0, y1 = float(t.get("x")), float(t.get("y")) + 3
            boxes.append((x0, y1 - 12, x0 + 6 * len(t.text), y1))
    assert len(boxes) >= len(report["pairs"])
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1], (a, b)


def test_a_png_picture_is_the_svg_rasterised_with_its_colours_and_text(run, tmp_path):
    import xml.etree.ElementTree as ET

    from PIL import Image, ImageColor

    ns = "{http://www.w3.org/2000/svg}"
    svg, png = tmp_path / "xstar.svg", tmp_path / "xstar.png"
    for path in (svg, png):
        r = run("match", "--expert", HUMAN, "--learner", H1, "--picture", str(path))
        assert r.returncode == 0, r.stderr
    root = ET.parse(svg).getroot()
    image = Image.open(png).convert("RGB")
    assert image.size == (int(float(root.get("width"))), int(float(root.get("height"))))
    # Every pair's colour is drawn where its discs are (discs of nodes close together overlap,
    # as both hips in a side view, so in one of its four discs at least).
    matched = [c for c in root.findall(f"{ns}circle") if c.get("class") == "matched"]
    seen = {}
    for c in matched:
        want = ImageColor.getrgb(c.get("fill"))
        x, y = int(float(c.get("cx"))), int(float(c.get("cy")))
        disc = image.crop((x - 3, y - 3, x + 4, y + 4)).getdata()
        hit = any(max(abs(g - w) for g, w in zip(p, want, strict=True)) <= 8 for p in disc)
        seen[c.get("data-pair")] = seen.get(c.get("data-pair"), False) or hit
    assert len(seen) == 14 and all(seen.values()), seen
    # The title's text is drawn (a font was found): dark pixels where it stands, none above it.
    title = root.find(f"{ns}text")
    x, y = float(title.get("x")), float(title.get("y"))
    dark = lambda box: sum(sum(p) < 200 for p in image.crop(box).getdata())  # noqa: E731
    assert dark((int(x), int(y) - 12, int(x) + 200, int(y) + 2)) > 100
    assert dark((int(x), 0, int(x) + 200, int(y) - 14)) == 0


def test_a_picture_of_an_unknown_format_is_refused_by_name(run, tmp_path):
    r = run("match", "--expert", HUMAN, "--learner", H1, "--picture", str(tmp_path / "x.jpg"))
    check_fails(r, "x.jpg: the name must end in .png or .svg (the format is read from it)")


def test_a_reader_that_stops_early_ends_the_output_quietly(kinecorr_bin):
    """`kinecorr graph FILE | head`: the pipe's reader is gone before the table is written."""
    import os
    import subprocess

    for args in (["graph", H1], ["match", "--expert", HUMAN, "--learner", H1]):
        r, w = os.pipe()
        os.close(r)
        try:
            done = subprocess.run([kinecorr_bin, *args], cwd=ROOT, stdout=w, stderr=subprocess.PIPE, text=True, timeout=60)
        finally:
            os.close(w)
        assert done.returncode == 0 and "panicked" not in done.stderr, (args, done.returncode, done.stderr)
