"""The figures, laid out like the paper's: one signal against time, state feedback in black and the
output-feedback runs for each eps in colour (co-simulated at h, dashed), each with its continuous-time
loop (Model Exchange, dotted, same colour), a zoom on the transient where it matters."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sfjrm_cosim.jobs.paper.claims import Analysis  # noqa: E402
from sfjrm_cosim.jobs.paper.runner import ME  # noqa: E402
from sfjrm_cosim.jobs.paper.scenarios import EPS_CLAMP, EPS_NO_CLAMP, CLAMPED, REMEDIES  # noqa: E402

UNITS = {"theta1": "rad", "xi1": "rad", "xi2": "rad/s", "xi3": "rad/s$^2$", "xi4": "rad/s$^3$", "u": "N.m",
         "d": "N.m"}
NAMES = {"theta1": r"$y = x_1 = \theta_1$", "xi2": r"$x_2 = \dot\theta_1$", "xi3": r"$x_3 = \ddot\theta_1$",
         "xi4": r"$x_4 = \dddot\theta_1$", "u": "u", "d": "disturbance d"}
EPS_COLOURS = {0.1: "tab:blue", 0.01: "tab:red", 0.005: "tab:green", 0.001: "tab:green"}


@dataclass
class Line:
    key: str
    label: str
    style: dict = field(default_factory=dict)
    refine: int | str = 1  # 1, 10 (h / 10) or ME


@dataclass
class Panel:
    signal: str  # a column, or "e1".."e4"
    lines: list
    xlim: tuple | None = None
    zoom: tuple | None = None  # (t0, t1) of an inset, y fitted to the data there
    symlog: float | None = None  # linthresh of a symlog y axis
    title: str = ""


def values(trace, signal):
    if signal.startswith("e"):
        i = signal[1]
        return trace[f"xi{i}"] - trace[f"xi_hat{i}"]
    return trace[signal]


def ylabel(signal):
    if signal.startswith("e"):
        i = int(signal[1])
        return rf"$e_{i} = x_{i} - \hat x_{i}$ [{UNITS[f'xi{i}']}]"
    return f"{NAMES.get(signal, signal)} [{UNITS.get(signal, '')}]"


def _draw(ax, a: Analysis, panel: Panel, lines):
    for ln in lines:
        if not a.ok(ln.key, ln.refine):
            continue
        r = a.trace(ln.key, ln.refine)
        ax.plot(r.time, values(r, panel.signal), label=ln.label, **{"lw": 1.0, **ln.style})


def figure(path: Path, a: Analysis, title: str, panels: list, ncols: int = 1):
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.4 * ncols, 3.6 * nrows), squeeze=False)
    for ax, panel in zip(axes.flat, panels):
        _draw(ax, a, panel, panel.lines)
        if panel.symlog:
            ax.set_yscale("symlog", linthresh=panel.symlog)
        if panel.xlim:
            ax.set_xlim(*panel.xlim)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(ylabel(panel.signal))
        ax.grid(True, alpha=0.3)
        if panel.title:
            ax.set_title(panel.title, fontsize=8)
        ax.legend(fontsize=7, loc="upper right" if panel.zoom else "best")
        if panel.zoom:
            ins = ax.inset_axes([0.55, 0.12, 0.42, 0.38])
            _draw(ins, a, panel, panel.lines)
            t0, t1 = panel.zoom
            ins.set_xlim(t0, t1)
            ys = [values(a.trace(ln.key, ln.refine), panel.signal)[
                (a.trace(ln.key, ln.refine).time >= t0) & (a.trace(ln.key, ln.refine).time <= t1)]
                for ln in panel.lines if a.ok(ln.key, ln.refine)]
            ys = np.concatenate([y for y in ys if len(y)]) if ys else np.array([0.0])
            lo, hi = float(np.nanmin(ys)), float(np.nanmax(ys))
            pad = 0.05 * (hi - lo or 1.0)
            ins.set_ylim(lo - pad, hi + pad)
            ins.tick_params(labelsize=6)
            ins.set_title(f"zoom {t0:g}..{t1:g} s", fontsize=6)
            ins.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


SFC = Line("sfc", "SFC", dict(color="k", lw=1.6))
SFC_ME = Line("sfc", "SFC, ME", dict(color="0.6", ls=":", lw=1.4), ME)


def me_line(ln: Line) -> Line:
    """The continuous-time loop (Model Exchange) of a co-simulated line: dotted, same colour."""
    return Line(ln.key, f"{ln.label}, ME", {**ln.style, "ls": ":", "lw": 1.2}, ME)


def ofc_lines(family, eps_values, sfc=SFC, me=True):
    """SFC and the OFC runs of a family, co-simulated at h (dashed) and, with me, as the continuous
    loop (dotted)."""
    cs = [Line(f"{family}_eps{e:g}", f"OFC, eps = {e:g}", dict(color=EPS_COLOURS[e], ls="--")) for e in eps_values]
    return [sfc] + cs + ([me_line(ln) for ln in cs] if me else [])


def all_figures(out: Path, a: Analysis, stop: float) -> list[Path]:
    """Every figure; returns their paths."""
    h = {k: a.outcome(k).step for k in ("sfc", "sfc_sgn")}
    z_sl = (0.5 * stop, 0.5 * stop + 0.005 * stop / 10)  # 5 ms of the sliding phase (50 steps of 1e-4 s)
    tv = {k: [a.outcome(k, r).chatter["tv_rate"] for r in (1, 10)] for k in ("sfc", "sfc_sgn")}
    made = [
        figure(out / "fig04_sfc_output.png", a, "Fig. 4: SMC output under state feedback (sat, boundary layer 0.05)",
               [Panel("theta1", [SFC, SFC_ME], zoom=(0.5 * stop, stop))]),
        figure(out / "fig05_sfc_states.png", a, "Fig. 5: states x2, x3, x4 (normal form) under state feedback",
               [Panel(s, [SFC, SFC_ME]) for s in ("xi2", "xi3", "xi4")], ncols=3),
        figure(out / "fig06_u_sgn.png", a, "Fig. 6: control input with sgn (state feedback, boundary_layer = 0)",
               [Panel("u", [Line("sfc_sgn", f"sgn, h = {h['sfc_sgn']:g} s", dict(color="tab:red", lw=0.6))],
                      zoom=z_sl, title=f"total variation of u, sliding phase: {tv['sfc_sgn'][0]:.3g} N.m/s (h = {h['sfc_sgn']:g} s), "
               f"{tv['sfc_sgn'][1]:.3g} N.m/s (h / 10)")]),
        figure(out / "fig07_u_sat.png", a, "Fig. 7: control input with sat (state feedback, boundary layer 0.05)",
               [Panel("u", [Line("sfc", f"sat, h = {h['sfc']:g} s", dict(color="tab:blue")),
                            Line("sfc", f"sat, h = {h['sfc'] / 10:g} s", dict(color="k", ls=":"), 10)],
                      zoom=z_sl, title=f"total variation of u, sliding phase: {tv['sfc'][0]:.3g} N.m/s "
                      f"(h = {h['sfc']:g} s), {tv['sfc'][1]:.3g} N.m/s (h / 10)")]),
        figure(out / "fig08_ofc_no_clamp.png", a, "Fig. 8: SFC and OFC without the input clamp",
               [Panel("theta1", ofc_lines("no_clamp", EPS_NO_CLAMP), zoom=(0, 0.1 * stop)),
                Panel("u", ofc_lines("no_clamp", EPS_NO_CLAMP), xlim=(0, 0.05 * stop), symlog=1.0,
                      title="u in the first 0.5 s (symlog)")], ncols=2),
        figure(out / "fig09_ofc_clamp.png", a, "Fig. 9: SFC and OFC with the clamp |u| <= 10 N.m (as published)",
               [Panel("theta1", ofc_lines("clamp10", EPS_CLAMP), zoom=(0, 0.1 * stop)),
                Panel("u", ofc_lines("clamp10", EPS_CLAMP), xlim=(0, 0.1 * stop), title="u in the first 1 s")],
               ncols=2),
    ]
    for n, s in ((10, "xi2"), (11, "xi3"), (12, "xi4")):
        made.append(figure(out / f"fig{n}_x{s[-1]}.png", a, f"Fig. {n}: state x{s[-1]} under SFC and OFC, clamp +-10",
                           [Panel(s, ofc_lines("clamp10", EPS_CLAMP), zoom=(0, 0.1 * stop))]))
    for n, i in ((13, 1), (14, 2), (15, 3), (16, 4)):
        lines = [ln for ln in ofc_lines("clamp10", EPS_CLAMP) if ln.key != "sfc"]
        made.append(figure(out / f"fig{n}_e{i}.png", a, f"Fig. {n}: estimation error e{i}, clamp +-10",
                           [Panel(f"e{i}", lines, zoom=(0.5 * stop, stop)),
                            Panel(f"e{i}", lines, xlim=(0, 0.05 * stop), symlog=10.0 ** (i - 4),
                                  title="first 0.5 s (symlog)")], ncols=2))
    made.append(figure(out / "fig09b_ofc_clamp_remedies.png", a,
                       "Fig. 9 with the remedies (the controller's options), clamp +-10 unless named",
                       [Panel("theta1", ofc_lines(r, EPS_CLAMP), zoom=(0, 0.1 * stop), title=CLAMPED[r][0])
                        for r in REMEDIES], ncols=2))
    made.append(figure(out / "figA_clamp100.png", a, "Alternative: the clamp +-100 N.m of the text",
                       [Panel("theta1", ofc_lines("clamp100", EPS_CLAMP), zoom=(0, 0.1 * stop)),
                        Panel("u", ofc_lines("clamp100", EPS_CLAMP), xlim=(0, 0.1 * stop), title="u, first 1 s")],
                       ncols=2))
    nf = Line("x0nf_sfc", "SFC, xi(0) = (0.1, 0, 0, 0)", dict(color="k", lw=1.6))
    x0_lines = [Line("sfc", "SFC, z(0) = (0.1, 0, 0, 0) (used)", dict(color="0.6", lw=1.6)), nf] + [
        Line(f"x0nf_eps{e:g}", f"OFC, xi(0) = (0.1, 0, 0, 0), eps = {e:g}", dict(color=EPS_COLOURS[e], ls="--"))
        for e in EPS_CLAMP]
    made.append(figure(out / "figA_x0_normal_form.png", a,
                       "Alternative: x(0) as the normal-form state (link at rest, spring holding it), clamp +-10",
                       [Panel("theta1", x0_lines, zoom=(0, 0.1 * stop)), Panel("u", x0_lines, xlim=(0, 0.1 * stop))],
                       ncols=2))
    bl = [Line("sfc_sgn", "sgn (phi = 0)", dict(color="tab:red", lw=0.5)),
          Line("sfc_bl0.005", "phi = 0.005", dict(color="tab:orange")), Line("sfc", "phi = 0.05 (used)", dict(color="k")),
          Line("sfc_bl0.5", "phi = 0.5", dict(color="tab:blue", ls="--"))]
    made.append(figure(out / "figA_boundary_layer.png", a, "Alternative: boundary-layer width phi of sat(s/phi), SFC",
                       [Panel("theta1", bl), Panel("u", bl, zoom=z_sl)], ncols=2))
    dl = [Line("dist_sfc", "SFC", dict(color="k", lw=1.6)),
          Line("dist_published", "OFC as published, eps = 0.01", dict(color="tab:red", ls="--")),
          Line("dist_remedies", "OFC, y(0) + estimate limits, eps = 0.01", dict(color="tab:blue", ls="--"))]
    made.append(figure(out / "figA_disturbance.png", a, "Alternative: matched disturbance d = 0.05 sin(2t) N.m",
                       [Panel("theta1", dl, zoom=(0.5 * stop, stop)), Panel("u", dl, zoom=(0.5 * stop, stop))],
                       ncols=2))
    conv = []
    for fam, eps_values in (("no_clamp", EPS_NO_CLAMP), ("clamp10", EPS_CLAMP)):
        lines = []
        for e in eps_values:
            k = f"{fam}_eps{e:g}"
            if a.ok(k):
                hk = a.outcome(k).step
                lines += [Line(k, f"eps = {e:g}, h = {hk:g} s", dict(color=EPS_COLOURS[e])),
                          Line(k, f"eps = {e:g}, continuous (ME)", dict(color="k", ls=":", lw=1.4), ME)]
        conv.append(Panel("theta1", lines, zoom=(0, 0.1 * stop),
                          title=f"{fam}: each run co-simulated at h and as the continuous loop (ME)"))
    made.append(figure(out / "figA_convergence.png", a,
                       "Co-simulation at h against the continuous-time loop (Model Exchange): Figs. 8 and 9", conv,
                       ncols=2))
    return made
