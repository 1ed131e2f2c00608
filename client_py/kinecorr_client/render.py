"""Frames of one env for `render_mode="rgb_array"` (and gymnasium's `RecordVideo`): a side view
(x forward, z up) of the simulated robot in grey, the reference person as the reward sees it in
blue, and X* in yellow, the camera following the robot. Drawn with Pillow from an `Inspect`
reply, so what is drawn is what the server simulates."""

import numpy as np

WIDTH, HEIGHT, SCALE = 480, 360, 150.0  # pixels, pixels per metre


def frame(ins: dict, env: int = 0) -> np.ndarray:
    """An HEIGHT x WIDTH x 3 uint8 image of env `env` of an `Inspect` reply (`Session.inspect`)."""
    try:
        from PIL import Image, ImageDraw
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise ImportError('render_mode needs Pillow: pip install "kinecorr-client[render]"') from e
    robot, person = ins["robot_nodes"][env], ins["reference_nodes"][env]
    cx = float(ins["base"][env][0])
    img = Image.new("RGB", (WIDTH, HEIGHT), (255, 255, 255))
    d = ImageDraw.Draw(img)

    def px(p):
        return (WIDTH / 2 + (p[0] - cx) * SCALE, HEIGHT - 30 - p[2] * SCALE)

    d.line([(0, HEIGHT - 30), (WIDTH, HEIGHT - 30)], fill=(180, 180, 180), width=2)
    for i, a in ins["pairs"]:
        d.line([px(person[i]), px(robot[a])], fill=(230, 190, 0), width=1)
    for pts, edges, colour in ((person, ins["reference_edges"], (50, 100, 200)), (robot, ins["robot_edges"], (90, 90, 90))):
        for i, j in edges:
            d.line([px(pts[i]), px(pts[j])], fill=colour, width=4)
        for p in pts:
            x, y = px(p)
            d.ellipse([x - 3, y - 3, x + 3, y + 3], fill=colour)
    d.text((8, 8), f"step {int(ins['steps'][env])}  d_C {float(ins['d_c'][env]):.2f} m", fill=(0, 0, 0))
    return np.asarray(img, dtype=np.uint8)
