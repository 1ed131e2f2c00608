"""Pictures from `kinecorr retarget --poses-out`: the calibration figure (person and robot side by
side, X* as yellow lines, joints labelled, in the style of the paper's Figure 1) and a GIF of the
retargeted motion (person and robot moving together, seen from the side).

Usage: python -m kinecorr_training.draw figure POSES.json OUT.png | ... gif POSES.json OUT.gif
"""

import json
import sys

from PIL import Image, ImageDraw, ImageFont

W, H = 1000, 760
PERSON, ROBOT, LINK, MATCH = (52, 101, 164), (90, 90, 90), (170, 170, 170), (235, 190, 0)


def to_screen(p, cx, scale, skew=0.25, side=False):
    x, y, z = p
    u = x if side else y + skew * x
    return (cx + scale * u, H - 60 - scale * z)


def body(draw, pts, edges, colour, width=4, radius=5):
    for i, j in edges:
        draw.line([pts[i], pts[j]], fill=colour, width=width)
    for p in pts:
        draw.ellipse([p[0] - radius, p[1] - radius, p[0] + radius, p[1] + radius], fill=colour)


def figure(poses, out):
    img = Image.new("RGB", (W, H), "white")
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    scale = 380
    e, r = poses["expert"], poses["learner"]
    # Side by side: the person to the left, the robot to the right (each centred on its root).
    pe = [to_screen((x, y - e["rest"][0][1], z), W * 0.28, scale) for x, y, z in e["rest"]]
    pr = [to_screen((x, y - r["rest"][0][1], z), W * 0.72, scale) for x, y, z in r["rest"]]
    for i, a in poses["pairs"]:
        d.line([pe[i], pr[a]], fill=MATCH, width=2)
    body(d, pe, e["edges"], PERSON)
    body(d, pr, r["edges"], ROBOT)
    for pts, names, anchor in ((pe, e["nodes"], "rm"), (pr, r["nodes"], "lm")):
        for k, (p, n) in enumerate(zip(pts, names, strict=True)):
            dx = -8 if anchor == "rm" else 8
            d.text((p[0] + dx, p[1] + (k % 2) * 9 - 4), n, fill="black", font=font, anchor=anchor)
    d.text((20, 16), f"X* between {e['name'].split('/')[-1]} and {r['name']} at calibration (yellow: matched joints)", fill="black", font=font)
    img.save(out)


def gif(poses, out, fps=25, robot="H1 (retargeted)"):
    e, r = poses["expert"], poses["learner"]
    step = max(1, round(poses["rate_hz"] / fps))
    frames = []
    scale = 330
    font = ImageFont.load_default()
    for k in range(0, len(e["frames"]), step):
        img = Image.new("RGB", (W, H), "white")
        d = ImageDraw.Draw(img)
        root_x = r["frames"][k][0][0]

        def shift(pts, root_x=root_x):
            return [(x - root_x, y, z) for x, y, z in pts]

        pe = [to_screen(p, W / 2, scale, side=True) for p in shift(e["frames"][k])]
        pr = [to_screen(p, W / 2, scale, side=True) for p in shift(r["frames"][k])]
        d.line([(0, H - 60), (W, H - 60)], fill=LINK, width=2)
        for i, a in poses["pairs"]:
            d.line([pe[i], pr[a]], fill=MATCH, width=1)
        body(d, pr, r["edges"], ROBOT, width=5)
        body(d, pe, e["edges"], PERSON, width=3, radius=4)
        d.text((20, 16), f"t = {k / poses['rate_hz']:5.2f} s   blue: reference person   grey: {robot}   yellow: X*", fill="black", font=font)
        frames.append(img.convert("P", palette=Image.Palette.ADAPTIVE, colors=32))
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=int(1000 * step / poses["rate_hz"]), loop=0, optimize=True)


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("figure", "gif"):
        sys.exit(__doc__)
    poses = json.load(open(sys.argv[2]))
    (figure if sys.argv[1] == "figure" else gif)(poses, sys.argv[3])
    print(sys.argv[3])


if __name__ == "__main__":
    main()
