"""The FMUs' icons, `model.png` at each archive's root (FMI 2.0, section 2.2.4): a small schematic of
each model, drawn with matplotlib.

    python -m sfjrm_cosim.icons [DIR]      # default: modelDescription/icon/ of the repository

writes DIR/FlexibleJointPlant.png, DIR/SmcHgoController.png and DIR/EncoderSensor.png. The PNGs are committed beside the
model descriptions (so that `cargo xtask dist` needs no Python); tests/fmus/test_icons.py draws them again
and compares the pixels with the committed files.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Rectangle  # noqa: E402

SIZE_IN, DPI = 2.0, 64  # 128 x 128 pixels
INK, ACCENT, LIGHT = "#1f2d3d", "#c0392b", "#dfe6ee"
ICON_DIR = Path(__file__).resolve().parents[2] / "modelDescription" / "icon"


def _canvas():
    fig = plt.figure(figsize=(SIZE_IN, SIZE_IN), dpi=DPI)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


def _spring(ax, start, end, turns=5, width=0.45):
    """A zigzag spring from start to end."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    along = end - start
    normal = np.array([-along[1], along[0]]) / np.hypot(*along)
    s = np.linspace(0.15, 0.85, 2 * turns + 1)
    offsets = width * np.array([0, *[(-1) ** k for k in range(1, 2 * turns)], 0])
    points = [start] + [start + si * along + oi * normal for si, oi in zip(s, offsets)] + [end]
    xs, ys = zip(*points)
    ax.plot(xs, ys, color=INK, lw=1.6, solid_joinstyle="miter")


def draw_plant(ax):
    """FlexibleJointPlant: the motor, the flexible joint (a spring K) and the link at angle theta1."""
    ax.add_patch(Rectangle((0.6, 0.8), 8.8, 0.5, color=INK))
    for x in np.arange(0.8, 9.4, 0.7):
        ax.plot([x, x - 0.45], [0.8, 0.2], color=INK, lw=1.0)
    ax.add_patch(Rectangle((1.0, 1.3), 2.6, 2.4, facecolor=LIGHT, edgecolor=INK, lw=1.8))
    ax.text(2.3, 2.5, "M", ha="center", va="center", fontsize=13, color=INK, fontweight="bold")
    _spring(ax, (3.6, 2.5), (5.9, 2.5))
    ax.text(4.75, 3.35, "K", ha="center", va="center", fontsize=11, color=INK)
    pivot = np.array([6.6, 2.5])
    ax.add_patch(Circle(pivot, 0.7, facecolor=LIGHT, edgecolor=INK, lw=1.8))
    angle = np.deg2rad(62)
    tip = pivot + 5.0 * np.array([np.cos(angle), np.sin(angle)])
    ax.plot([pivot[0], tip[0]], [pivot[1], tip[1]], color=INK, lw=4.0, solid_capstyle="round")
    ax.add_patch(Circle(tip, 0.75, color=ACCENT))
    ax.plot([pivot[0], pivot[0] + 2.6], [pivot[1], pivot[1]], color=INK, lw=0.9, ls=(0, (2, 2)))
    ax.add_patch(FancyArrowPatch(pivot + (2.2, 0), pivot + 2.2 * np.array([np.cos(angle), np.sin(angle)]),
                                 connectionstyle="arc3,rad=0.35", arrowstyle="-|>", mutation_scale=9,
                                 color=ACCENT, lw=1.2))
    ax.text(9.3, 3.9, "θ₁", ha="center", va="center", fontsize=12, color=ACCENT)


def _block(ax, x, y, w, h, label):
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.1,rounding_size=0.3",
                                facecolor=LIGHT, edgecolor=INK, lw=1.8))
    ax.text(x + w / 2, y + h / 2, label, ha="center", va="center", fontsize=12, color=INK,
            fontweight="bold")


def _arrow(ax, points, label=None, at=None):
    xs, ys = zip(*points)
    ax.plot(xs[:-1] + (xs[-1],), ys, color=INK, lw=1.4)
    ax.add_patch(FancyArrowPatch(points[-2], points[-1], arrowstyle="-|>", mutation_scale=11,
                                 color=INK, lw=1.4))
    if label:
        ax.text(*at, label, ha="center", va="center", fontsize=11, color=ACCENT)


def draw_controller(ax):
    """SmcHgoController: y -> high-gain observer -> xi_hat -> sliding-mode law with clamp -> u."""
    _block(ax, 3.0, 6.0, 4.0, 2.2, "HGO")
    _block(ax, 3.0, 1.6, 4.0, 2.2, "SMC")
    _arrow(ax, [(0.3, 7.1), (2.9, 7.1)], "y", (1.2, 7.8))
    _arrow(ax, [(5.0, 5.9), (5.0, 3.9)], "ξ̂", (5.9, 4.9))
    _arrow(ax, [(7.1, 2.7), (9.7, 2.7)], "u", (8.8, 3.4))
    # sat(s / phi) under the SMC block
    xs = np.array([3.4, 4.3, 5.7, 6.6])
    ys = np.array([0.45, 0.45, 1.15, 1.15])
    ax.plot(xs, ys, color=ACCENT, lw=1.6)


def draw_sensor(ax):
    """EncoderSensor: a code disc with its counts, theta in, the sampled staircase out."""
    centre = np.array([3.2, 6.2])
    ax.add_patch(Circle(centre, 2.5, facecolor=LIGHT, edgecolor=INK, lw=1.8))
    for k in range(16):
        a = 2 * np.pi * k / 16
        inner, outer = centre + 1.7 * np.array([np.cos(a), np.sin(a)]), centre + 2.5 * np.array([np.cos(a), np.sin(a)])
        ax.plot([inner[0], outer[0]], [inner[1], outer[1]], color=INK, lw=1.2)
    ax.add_patch(Circle(centre, 0.35, color=INK))
    _arrow(ax, [(6.0, 6.2), (9.7, 6.2)], "θ", (7.8, 7.0))
    # The measured angle: a sampled and quantized staircase under the disc.
    steps_x = np.arange(0.6, 9.6, 1.1)
    levels = np.round(1.0 + 1.8 * np.sin(np.linspace(0.0, 2.6, steps_x.size)) * 1.1, 0) * 0.6 + 0.6
    ax.step(steps_x, levels, where="post", color=ACCENT, lw=1.8)
    ax.plot([0.4, 9.6], [0.5, 0.5], color=INK, lw=1.0)


MODELS = {"FlexibleJointPlant": draw_plant, "SmcHgoController": draw_controller, "EncoderSensor": draw_sensor}


def write(model: str, path: Path) -> Path:
    fig, ax = _canvas()
    MODELS[model](ax)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, metadata={"Software": None}, pil_kwargs={"optimize": True})
    plt.close(fig)
    return path


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else ICON_DIR
    for model in MODELS:
        print(f"wrote {write(model, out / f'{model}.png')}")


if __name__ == "__main__":
    main()
