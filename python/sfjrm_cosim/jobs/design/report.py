"""The design's files: per hardware OUT/<name>/summary.{json,md}, trials.csv (every setting the
search evaluated), verification.csv (every verification run), pareto.png and sensitivity.png; and
OUT/summary.md, the table over every hardware designed into OUT."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from sfjrm_cosim.jobs.design import objective, space  # noqa: E402
from sfjrm_cosim.jobs.design.hardware import SENSORS  # noqa: E402
from sfjrm_cosim.provenance import finite  # noqa: E402
from sfjrm_cosim.jobs.sensor_study import grid  # noqa: E402

GRID_LABELS = {x.name: x.label for x in grid.SENSORS}

MEASURES = ["score", "quiet", "stabilized", "sets", "fraction", "settling_time", "rms_du", "clamp_fraction",
            "tracking_rms_error", "tracking_rms_du", "tracking_clamp_fraction", "regulation_rms_du",
            "regulation_clamp_fraction", "violation", "failed_runs"]
LABELS = {"recommended": "recommended", "paper": "the paper's", "paper_best_eps": "the paper's, sensor study's eps"}
OBJECTIVE = (f"quiet first (RMS of the increments of u at most {objective.MAX_DU:.0%} of u_max in both scenarios "
             f"and as the sets' median over their last 5 s; at most {objective.MAX_CLAMP:.0%} of the time at the "
             "clamp in both scenarios and as the sets' mean); then the fraction of sets stabilized (the campaign's "
             "criterion: max abs(theta1) over the last 1 s < 0.01 rad); then the median settling time and the "
             "RMS tracking error of the rest-to-rest move")


def _g(x, fmt=".3g"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-" if x is None or math.isnan(x) else "never"
    return format(x, fmt)


def write_hardware(out: Path, s: dict, trials: list[dict], rows: dict[str, list[dict]]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with (out / "trials.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow([*space.NAMES, *MEASURES])
        for t in trials:
            w.writerow([t["setting"][n] for n in space.NAMES] + [t.get(m) for m in MEASURES])
    with (out / "verification.csv").open("w", newline="") as f:
        columns = ["setting", "index", "stabilized", "settling_time", "rms_du", "clamp_fraction", "peak_u",
                   "final_theta1", "error"]
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for label, rs in rows.items():
            for r in rs:
                w.writerow({"setting": label, **{k: r[k] for k in columns[1:]}})
    pngs = [pareto_figure(out / "pareto.png", s, trials), sensitivity_figure(out / "sensitivity.png", s)]
    (out / "summary.json").write_text(json.dumps(finite(s), indent=1, allow_nan=False) + "\n")
    (out / "summary.md").write_text("\n".join(markdown(s, [p.name for p in pngs if p], trials)) + "\n")


INFINITE = {"settling_time", "rms_du", "tracking_rms_error", "tracking_rms_du", "regulation_rms_du", "violation"}
"""The measures a summary.json holds as null where they were inf (`provenance.finite`)."""


def revive(x, key=None):
    """A summary read from summary.json with its nulls as the job had them: inf for the measures of
    ``INFINITE`` (and the settling percentiles), NaN for the sensor study's eps where none was quiet."""
    if isinstance(x, dict):
        return {k: revive(v, k) for k, v in x.items()}
    if isinstance(x, list):
        return [revive(v, key) for v in x]
    if x is None and (key in INFINITE or key == "settling_percentiles"):
        return math.inf
    if x is None and key == "paper_best_eps":
        return math.nan
    return x


def read_trials(path: Path) -> list[dict]:
    """trials.csv as the job's trials: the setting and the measures."""
    out = []
    for row in csv.DictReader(path.open()):
        setting = {n: (float(row[n]) if row[n] else None) for n in space.NAMES}
        m = {k: (row[k] == "True" if k == "quiet" else int(row[k]) if k in ("stabilized", "sets", "failed_runs")
                 else float(row[k])) for k in MEASURES if row.get(k) not in (None, "")}
        out.append({"setting": setting, **m})
    return out


def replot(out: Path) -> int:
    """Redraw every OUT/<hardware>/ (figures and summary.md) from its summary.json and trials.csv,
    without running anything; the number of folders."""
    found = sorted(out.glob("*/summary.json"), key=lambda p: _order(p.parent.name))
    for path in found:
        s = revive(json.loads(path.read_text()))
        trials = read_trials(path.parent / "trials.csv")
        pngs = [pareto_figure(path.parent / "pareto.png", s, trials), sensitivity_figure(path.parent / "sensitivity.png", s)]
        (path.parent / "summary.md").write_text("\n".join(markdown(s, [p.name for p in pngs if p], trials)) + "\n")
    write_table(out)
    return len(found)


def verified_cells(m: dict) -> list[str]:
    lo, hi = m["ci95"]
    p50, p90 = m["settling_percentiles"]
    return [f"{m['stabilized']} / {m['sets']} = {m['fraction']:.3f} ({lo:.3f}, {hi:.3f})",
            "yes" if m["quiet"] else f"no ({m['violation']:.2g})", _g(m["rms_du"]), _g(m["tracking_rms_du"]),
            f"{100 * m['clamp_fraction']:.2g} %", f"{_g(p50)} / {_g(p90)}", _g(m["tracking_rms_error"])]


VERIFIED_HEAD = ["stabilized (Wilson 95 %)", "quiet", "RMS du, sets' median [N.m]", "RMS du, tracking [N.m]",
                 "at the clamp (sets' mean)", "settling time p50 / p90 [s]", "RMS tracking error [rad]"]


def grid_table(s: dict, trials: list[dict]) -> list[str]:
    """A grid over two parameters as a table of the stabilized sets (* = not quiet); none otherwise."""
    axes = grid_axes(s)
    if s["search"]["method"] != "grid" or len(axes) != 2:
        return []
    (a, rows), (b, columns) = axes
    cells = {(t["setting"][a], t["setting"][b]): t for t in trials
             if all(t["setting"][n] == v for n, v in s["fixed"].items())}
    out = ["", f"Every point of the grid (on the search's sets): the sets stabilized of {s['search_sets']} "
               f"(* = not quiet), {a} down, {b} across:", "",
           f"| {a} | " + " | ".join(f"{v:g}" for v in columns) + " |", "|---|" + "---|" * len(columns)]
    for r in rows:
        out.append(f"| {r:g} | " + " | ".join(
            (f"{cells[(r, c)]['stabilized']}{'' if cells[(r, c)]['quiet'] else '*'}" if (r, c) in cells else "")
            for c in columns) + " |")
    return out


SET = re.compile(r"(\w+) in \{([^}]*)\}")


def grid_axes(s: dict) -> list[tuple[str, list[float]]]:
    """(name, values) of each searched parameter of a grid design, from its space's text."""
    text = "; ".join(s["space"])
    out = [(name, sorted(float(v) for v in values.split(","))) for name, values in SET.findall(text)]
    k = s["search"].get("grid_per_range")
    for name, low, high in RANGE.findall(text):
        if not k:
            return []
        out.append((name, space.Parameter(name, float(low), float(high)).grid(k)))
    return sorted(out, key=lambda nv: space.NAMES.index(nv[0]))


def markdown(s: dict, pngs: list[str], trials: list[dict] = ()) -> list[str]:
    hw, rec, ver = s["hardware"], s["recommended"], s["verification"]
    lines = [f"# Controller design: {s['label']}", "", s["written_by"] + ".", "",
             f"Hardware: {s['label']}, clamp u_max = {hw['u_max']:g} N.m; uncertainty: M, L, K, I, J within "
             f"+-{100 * hw['uncertainty']:g} % and the campaign's disturbance (amplitude 0 to 0.05 N.m, 0.5 to "
             f"10 rad/s). Output feedback with the peaking remedies (observer started at y).", "",
             f"Objective: {OBJECTIVE}.", "",
             "Search space: " + "; ".join(s["space"])
             + (("; fixed: " + ", ".join(f"{k} = {'the paper' + chr(39) + 's' if v is None else format(v, 'g')}"
                                        for k, v in s["fixed"].items())) if s["fixed"] else "") + ".",
             "",
             f"Search: {s['search']['method']} (seed {s['seed']}), {s['search']['evaluations']} settings, each on "
             f"{s['search_sets']} parameter sets (seed {s['seed']}) and the sensor study's two scenarios"
             + (f", then {s['search']['polish_rounds']} round(s) of the sensitivity's lines through the best "
                "(a coordinate search)" if s["search"].get("polish_rounds") else "")
             + (f"; {s['search']['resumed']} of them read back from an interrupted run's journal"
                if s["search"]["resumed"] else "") + f"; wall time {s['wall_time_s']:.0f} s.", "",
             "## Recommended setting", "", f"**{space.text(rec['setting'])}**", "",
             f"On the search's sets: {rec['stabilized']} / {rec['sets']} stabilized, "
             f"{'quiet' if rec['quiet'] else 'not quiet'}. Estimate limits: "
             + ", ".join(f"{_g(v)}" for v in rec["limits"].values()) + " (xi_hat_limit1..4).", "",
             f"## Verified on {s['verify_sets']} fresh parameter sets (seed {s['verify_seed']})", "",
             "| setting | " + " | ".join(VERIFIED_HEAD) + " |", "|---|" + "---|" * len(VERIFIED_HEAD)]
    for label, m in ver.items():
        lines.append(f"| {LABELS[label]}: {space.text(m['setting'])} | " + " | ".join(verified_cells(m)) + " |")
    r = ver["recommended"]
    verdict = (f"The recommended setting **stabilizes {r['fraction']:.1%}** of the fresh sets (Wilson 95 % "
               f"interval {r['ci95'][0]:.3f} to {r['ci95'][1]:.3f}) and is {'quiet' if r['quiet'] else 'not quiet'}: "
               + ("it reaches 99 %." if r["holds"] else "**no setting the search found reaches 99 %** here."))
    lines += grid_table(s, list(trials))
    lines += ["", verdict, "",
              f"The paper's setting at each eps of the sensor study (on the search's sets; the sensor study's rule, "
              f"the smallest tracking RMS among settings that do not chatter in tracking, picks eps = "
              f"{_g(s['paper_best_eps'], 'g')}):", "",
              "| eps | stabilized | quiet | RMS du, sets [N.m] | RMS du, tracking [N.m] | RMS tracking error [rad] |",
              "|---|---|---|---|---|---|"]
    for t in s["paper_eps_scan"]:
        lines.append(f"| {t['setting']['eps']:g} | {t['stabilized']} / {t['sets']} | {'yes' if t['quiet'] else 'no'} | "
                     f"{_g(t['rms_du'])} | {_g(t['tracking_rms_du'])} | {_g(t['tracking_rms_error'])} |")
    if s["sensitivity"]:
        lines += ["", "## Sensitivity", "",
                  "The recommended setting with one parameter moved over its range (on the search's sets): "
                  "the stabilized sets at each value (* = not quiet).", ""]
        for name, ts in s["sensitivity"].items():
            cells = ", ".join(f"{t['setting'][name]:g}: {t['stabilized']}{'' if t['quiet'] else '*'}" for t in ts)
            lines.append(f"- {name}: {cells}")
    lines += [""] + [f"![{p}]({p})" for p in pngs]
    return lines


def pareto_figure(path: Path, s: dict, trials: list[dict]) -> Path:
    """Stabilized fraction against RMS tracking error, coloured by RMS du; the quiet Pareto front."""
    fig, ax = plt.subplots(figsize=(8, 5.5))
    ok = [t for t in trials if math.isfinite(t.get("tracking_rms_error", math.inf))
          and math.isfinite(t.get("rms_du", math.inf)) and t["rms_du"] > 0]
    if ok:
        du = np.array([t["rms_du"] for t in ok])
        norm = LogNorm(du.min(), max(du.max(), du.min() * 1.01))
        for quiet, marker in ((True, "o"), (False, "x")):
            pts = [t for t in ok if t["quiet"] == quiet]
            if pts:
                sc = ax.scatter([t["tracking_rms_error"] for t in pts], [t["fraction"] for t in pts],
                                c=[t["rms_du"] for t in pts], norm=norm, cmap="viridis", marker=marker, s=18,
                                label="quiet" if quiet else "not quiet")
        fig.colorbar(sc, ax=ax, label="RMS du, sets' median [N.m]")
        front = [ok[i] for i in objective.pareto(ok)]
        ax.scatter([t["tracking_rms_error"] for t in front], [t["fraction"] for t in front], s=60,
                   facecolors="none", edgecolors="r", lw=1,
                   label="Pareto set (quiet; fraction, tracking error, RMS du)")
    rec = s["recommended"]
    if math.isfinite(rec.get("tracking_rms_error", math.inf)):
        ax.plot(rec["tracking_rms_error"], rec["fraction"], "r*", ms=14, label="recommended")
    ax.set_xscale("log")
    ax.set_xlabel("RMS tracking error of the rest-to-rest move [rad]")
    ax.set_ylabel(f"fraction stabilized of {s['search_sets']} sets")
    ax.set_title(f"Design for {s['label']}: every setting evaluated", fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def sensitivity_figure(path: Path, s: dict) -> Path | None:
    sens = s["sensitivity"]
    if not sens:
        return None
    fig, axes = plt.subplots(1, len(sens), figsize=(3.2 * len(sens), 3.4), squeeze=False)
    for ax, (name, ts) in zip(axes[0], sens.items()):
        x = [t["setting"][name] for t in ts]
        ax.plot(x, [t["fraction"] for t in ts], "-", color="C0")
        ax.scatter(x, [t["fraction"] for t in ts], c=["C0" if t["quiet"] else "C3" for t in ts], zorder=3, s=16)
        if s["recommended"]["setting"][name] is not None:  # None: the paper's c, not a pole
            ax.axvline(s["recommended"]["setting"][name], color="k", ls=":", lw=1)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(f"{name} [{space.UNITS[name]}]" if space.UNITS[name] else name)
    axes[0][0].set_ylabel("fraction stabilized (red: not quiet)")
    fig.suptitle(f"Sensitivity around the recommended setting: {s['label']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def line(s: dict) -> str:
    r = s["verification"]["recommended"]
    return (f"{s['hardware']['name']}: {space.text(r['setting'])}: stabilized {r['stabilized']} / {r['sets']} "
            f"(Wilson 95 % {r['ci95'][0]:.3f}..{r['ci95'][1]:.3f}), {'quiet' if r['quiet'] else 'not quiet'}; "
            f"{s['search']['evaluations']} settings in {s['wall_time_s']:.0f} s")


def _order(name: str) -> tuple:
    names = list(SENSORS)
    return (names.index(name) if name in names else len(names), name)


def write_table(out: Path) -> int:
    """OUT/summary.md: one row per OUT/<hardware>/summary.json (the seven sensors first, in the sensor
    study's order); the number of rows."""
    found = sorted((p for p in out.glob("*/summary.json")), key=lambda p: _order(p.parent.name))
    summaries = [json.loads(p.read_text()) for p in found]
    head = ["hardware", "recommended setting", *[f"recommended: {h}" for h in VERIFIED_HEAD[:2]],
            "RMS tracking error [rad]", "paper's setting: stabilized, quiet", "sensor study's eps: stabilized, quiet"]
    lines = ["# Controller settings per encoder", "",
             "Each row: `cargo xtask design` for that hardware (its own summary says its command and time). "
             f"Objective: {OBJECTIVE}. Every figure is verified on fresh parameter sets, not the search's.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in summaries:
        v = s["verification"]
        r = v["recommended"]

        def short(m):
            return (f"{m['fraction']:.3f} ({m['ci95'][0]:.3f}, {m['ci95'][1]:.3f}), "
                    f"{'quiet' if m['quiet'] else 'not quiet'}") if m else "-"

        eps_cell = short(v.get("paper_best_eps"))
        if "paper_best_eps" in v:
            eps_cell = f"eps = {v['paper_best_eps']['setting']['eps']:g}: " + eps_cell
        else:
            eps_cell = "(the paper's eps)"
        lines.append(f"| {s['label']} ([{s['hardware']['name']}]({s['hardware']['name']}/summary.md)) | "
                     f"{space.text(r['setting'])} | {r['stabilized']} / {r['sets']} = {r['fraction']:.3f} "
                     f"({r['ci95'][0]:.3f}, {r['ci95'][1]:.3f}) | {'yes' if r['quiet'] else 'no'} | "
                     f"{_g(r['tracking_rms_error'])} | {short(v['paper'])} | {eps_cell} |")
    lines += ["", "In short (eps [s], L [rad/s4], phi [rad/s3], the limits' factor, the surface's pole [1/s] or the "
              "paper's c; verified fraction stabilized with its Wilson 95 % interval; quiet):", "",
              "| hardware | eps | L | phi | limits | pole | stabilized | quiet |", "|---|---|---|---|---|---|---|---|"]
    notes = []
    for s in summaries:
        r = s["verification"]["recommended"]
        st = r["setting"]
        pole = "paper" if st["surface_pole"] is None else f"{st['surface_pole']:.3g}"
        lines.append(f"| {short_label(s)} | {st['eps']:.3g} | {st['disturbance_bound']:.4g} | "
                     f"{st['boundary_layer']:.3g} | {st['limit_factor']:.3g} | {pole} | {r['fraction']:.3f} "
                     f"({r['ci95'][0]:.3f}, {r['ci95'][1]:.3f}) | {'yes' if r['quiet'] else 'no'} |")
        if edges(s):
            notes.append(f"{short_label(s)}: " + ", ".join(edges(s)))
    if notes:
        lines += ["", "At the edge of the searched space (a wider range may do better): " + "; ".join(notes) + "."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return len(summaries)


RANGE = re.compile(r"(\w+) in \[([^,\]]+), ([^\]]+)\]")


def edges(s: dict) -> list[str]:
    """The searched ranges whose bound the recommended setting sits at (within 2 %): a wider range
    may do better there."""
    out = []
    for name, low, high in RANGE.findall("; ".join(s["space"])):
        v = s["verification"]["recommended"]["setting"][name]
        if v is None:
            continue
        if v <= float(low) * 1.02:
            out.append(f"{SHORT[name]} at its lower bound")
        elif v >= float(high) / 1.02:
            out.append(f"{SHORT[name]} at its upper bound")
    return out


SHORT = {"eps": "eps", "disturbance_bound": "L", "boundary_layer": "phi", "limit_factor": "limits",
         "surface_pole": "pole"}


def short_label(s: dict) -> str:
    """The sensor study's label for its seven sensors at 1 kHz, else the hardware's own."""
    hw = s["hardware"]
    if hw["name"] in GRID_LABELS:
        return GRID_LABELS[hw["name"]]
    return s["label"]
