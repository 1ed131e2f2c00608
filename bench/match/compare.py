"""Runs pygmtools (numpy backend) on the instances bench-match wrote and compares with Kinecorr.

For each instance both sides start from the same two graphs: pygmtools builds K with
`build_aff_mat` from the same Eq. 3 (node features: position, quaternion, degree; edge feature:
length), then solves it with IPFP, RRWM and SM. Times include affinity construction on both sides.
All objectives are evaluated with the same dense K, so they are comparable.

Usage: compare.py match.json [--reps N] [--markdown OUT.md]
"""

import argparse
import json
import platform
import statistics
import time

import numpy as np
import pygmtools as pygm

pygm.set_backend("numpy")


def node_features(g):
    return np.concatenate([np.array(g["positions"]), np.array(g["quaternions"]), np.array(g["degrees"], float)[:, None]], axis=1)


def edge_arrays(g):
    p = np.array(g["positions"])
    e = np.array(g["edges"], dtype=np.int64).reshape(-1, 2)
    both = np.concatenate([e, e[:, ::-1]])  # undirected edges are given both ways
    length = np.linalg.norm(p[both[:, 0]] - p[both[:, 1]], axis=1)[:, None]
    return length, both


def make_fns(cfg):
    aff, dist = cfg["affinity"], cfg["distance"]

    def node_aff(f1, f2):
        d_t = np.linalg.norm(f1[..., :, None, :3] - f2[..., None, :, :3], axis=-1)
        dot = np.abs(np.sum(f1[..., :, None, 3:7] * f2[..., None, :, 3:7], axis=-1)).clip(0.0, 1.0)
        angle = 2.0 * np.arccos(dot)
        d_v = dist["translation_weight"] * d_t + dist["rotation_weight"] * angle
        d_s = f1[..., :, None, 7] - f2[..., None, :, 7]
        return np.exp(-(aff["w_s"] * d_s**2 + aff["w_v"] * d_v**2) / aff["sigma_v"])

    def edge_aff(e1, e2):
        return np.exp(-((e1[..., :, None, 0] - e2[..., None, :, 0]) ** 2) / aff["sigma_e"])

    return node_aff, edge_aff


def build(inst, fns):
    g1, g2 = inst["g1"], inst["g2"]
    e1, c1 = edge_arrays(g1)
    e2, c2 = edge_arrays(g2)
    return pygm.utils.build_aff_mat(node_features(g1), e1, c1, node_features(g2), e2, c2, node_aff_fn=fns[0], edge_aff_fn=fns[1])


SOLVERS = {
    "ipfp": lambda K, n1, n2: pygm.ipfp(K, n1, n2),
    "rrwm": lambda K, n1, n2: pygm.hungarian(pygm.rrwm(K, n1, n2)),
    "sm": lambda K, n1, n2: pygm.hungarian(pygm.sm(K, n1, n2)),
}


def objective(K, X):
    x = np.asarray(X, float).reshape(X.shape).flatten(order="F")  # pygmtools: index j * n1 + i
    return float(x @ K @ x)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("json")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--markdown")
    args = ap.parse_args()
    data = json.load(open(args.json))
    fns = make_fns(data["config"])
    rows = {}
    for inst in data["instances"]:
        n1, n2 = len(inst["g1"]["degrees"]), len(inst["g2"]["degrees"])
        K = build(inst, fns)
        ours = np.zeros((n1, n2))
        for i, a in enumerate(inst["assignment"]):
            if a >= 0:
                ours[i, a] = 1.0
        r = {"ours_s": inst["seconds"], "ours_obj": objective(K, ours), "general_s": inst["general_seconds"]}
        assert abs(r["ours_obj"] - inst["objective"]) <= 1e-6 * max(1.0, abs(r["ours_obj"])), (
            f"K differs between the implementations: {r['ours_obj']} vs {inst['objective']}"
        )
        times = []
        for _ in range(args.reps):
            t0 = time.perf_counter()
            build(inst, fns)
            times.append(time.perf_counter() - t0)
        r["build_s"] = statistics.median(times)
        truth = inst.get("truth")
        if truth:
            known = [(i, t) for i, t in enumerate(truth) if t >= 0]
            r["ours_acc"] = sum(inst["assignment"][i] == t for i, t in known) / len(known)
            r["general_acc"] = sum(inst["general_assignment"][i] == t for i, t in known) / len(known)
        for name, solve in SOLVERS.items():
            times = []
            for _ in range(args.reps):
                t0 = time.perf_counter()
                X = solve(K, n1, n2)
                times.append(time.perf_counter() - t0)
            r[name + "_s"] = r["build_s"] + statistics.median(times)
            r[name + "_obj"] = objective(K, X)
            if truth:
                r[name + "_acc"] = sum(X[i, t] > 0.5 for i, t in known) / len(known)
        rows.setdefault(inst["family"], []).append(r)

    med = statistics.median
    lines = [
        f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
        f"pygmtools {pygm.__version__}, numpy {np.__version__}; {args.reps} timed repetitions per pygmtools solve, "
        "101 per Kinecorr solve; medians over instances.",
        "",
        "| family | instances | Kinecorr (us) | pygmtools IPFP (us) | RRWM (us) | SM (us) | speed-up vs IPFP | "
        "objective vs IPFP | vs RRWM | vs SM | vs best pygmtools (min over instances) | instances below best | accuracy Kinecorr / IPFP / RRWM |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    worst = 1e9
    for fam, rs in rows.items():
        speed = med(r["ipfp_s"] / r["ours_s"] for r in rs)
        ratio = {s: med(r["ours_obj"] / r[s + "_obj"] for r in rs) for s in SOLVERS}
        per_instance = [r["ours_obj"] / max(r[s + "_obj"] for s in SOLVERS) for r in rs]
        vs_best = min(per_instance)
        below = sum(v < 1.0 - 1e-9 for v in per_instance)
        worst = min(worst, vs_best)
        acc = "n/a"
        if "ours_acc" in rs[0]:
            acc = " / ".join(f"{100 * statistics.mean(r[k] for r in rs):.1f}%" for k in ("ours_acc", "ipfp_acc", "rrwm_acc"))
        lines.append(
            f"| {fam} | {len(rs)} | {1e6 * med(r['ours_s'] for r in rs):.0f} | {1e6 * med(r['ipfp_s'] for r in rs):.0f} | "
            f"{1e6 * med(r['rrwm_s'] for r in rs):.0f} | {1e6 * med(r['sm_s'] for r in rs):.0f} | {speed:.1f}x | "
            f"{ratio['ipfp']:.3f} | {ratio['rrwm']:.3f} | {ratio['sm']:.3f} | {vs_best:.4f} | {below} | {acc} |"
        )
    lines.append("")
    lines.append(f"Worst objective ratio Kinecorr / best pygmtools solver on any instance: {worst:.4f}")
    lines += [
        "",
        'The general matcher (`method = "tree"`, unmatched nodes allowed, no K) on the same instances, against pygmtools IPFP:',
        "",
        "| family | general matcher (us) | pygmtools IPFP (us) | speed-up vs IPFP | accuracy general / IPFP |",
        "|---|---|---|---|---|",
    ]
    for fam, rs in rows.items():
        speed = med(r["ipfp_s"] / r["general_s"] for r in rs)
        acc = "n/a"
        if "general_acc" in rs[0]:
            acc = " / ".join(f"{100 * statistics.mean(r[k] for r in rs):.1f}%" for k in ("general_acc", "ipfp_acc"))
        lines.append(f"| {fam} | {1e6 * med(r['general_s'] for r in rs):.0f} | {1e6 * med(r['ipfp_s'] for r in rs):.0f} | {speed:.1f}x | {acc} |")
    lines += ["", "| large pair (random tree vs its 1 cm jittered copy) | general matcher (ms) | nodes matched to their copy |", "|---|---|---|"]
    for big in data["large"]:
        lines.append(f"| {big['nodes']} nodes | {1e3 * big['seconds']:.2f} | {100 * big['accuracy']:.1f}% |")
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text + "\n")


if __name__ == "__main__":
    main()
