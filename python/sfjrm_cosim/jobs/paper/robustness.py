"""The paper's robustness claim (section 5, in the text, no figure), judged by the campaign's sweep of
the disturbance bound L: the paper job runs it itself (`measure`, on the native master, into
OUT/robustness/sweep/), or takes the summary.json of a sweep run before (``--sweep-summary``); it
gives the verdict at the controller's L = 5 and the smallest L at which the claim holds, with what
that L costs."""

from __future__ import annotations

import json
from pathlib import Path

from sfjrm_cosim.jobs.campaign.sweep import holding_range, holds

SWEEP = "disturbance_bound=5,10,20,50,100,200,400"
OWN_SWEEP = Path("robustness") / "sweep" / "summary.json"  # under the paper job's folder
COMMAND = "cargo xtask paper"
DEFAULT_L = 5.0  # the controller's disturbance_bound
NAME = "robust to parameter variations of up to +-20 % with a matched disturbance"
FIGURE = "text"
LABELS = {"sfc": "state feedback", "ofc_remedies": "output feedback with the remedies",
          "ofc_remedies_eps0.001": "output feedback with the remedies at eps = 0.001"}


def _pct(x: float) -> str:
    return f"{100 * x:.3g} %"


def cost(e: dict) -> str:
    return (f"median peak |u| {e['median_peak_u']:.3g} N.m (max {e['max_peak_u']:.3g}), time in the clamp "
            f"{_pct(e['mean_clamp_fraction'])}, chattering {e['median_hp_rms']:.3g} N.m")


def judged(entries: list[dict]) -> str:
    """'does not hold with L = 5; holds with L >= X (cost: ...)' and its variants, for one controller."""
    by = {e["value"]: e for e in entries}
    at_default = by.get(DEFAULT_L)
    head = (f"L = {DEFAULT_L:g} not swept" if at_default is None else
            ("holds" if holds(at_default) else "does not hold") + f" with L = {DEFAULT_L:g}")
    r = holding_range(entries)
    if r is None:
        return f"{head}; does not hold up to L = {max(by):g}"
    low, high, again = r
    tail = f" (cost: {cost(by[low])})" + ("" if again is None else f"; holds up to L = {high:g}, not at L = {again:g}")
    return f"{head}{tail}" if low == DEFAULT_L else f"{head}; holds with L >= {low:g}{tail}"


ME_NOT_RUN = ["not run: the sweep co-simulates", "n/a (the sweep co-simulates)",
              "the campaign's sweep runs co-simulations only"]


def measure(out: Path, dist: Path, workers: int, origin, n: int | None = None) -> Path:
    """The campaign's sweep of L (its first ``n`` sets, sweep.DEFAULT_N by default; state feedback and
    output feedback with the remedies) on the native master into OUT/robustness/sweep/; returns its
    summary.json."""
    from sfjrm_cosim.jobs.campaign import job, sweep  # Dask: only here

    print(f"robustness: the sweep {SWEEP} into {out / OWN_SWEEP.parent}", flush=True)
    job.run(n or sweep.DEFAULT_N, 1, workers, None, out / OWN_SWEEP.parent.parent, 10.0, dist, show_progress=False,
            origin=origin, sweep_text=SWEEP, master="native")
    return out / OWN_SWEEP


def row(path: Path) -> list[str]:
    """The claims table's row: claim, figure, measured, verdict (co-simulation), and the Model Exchange
    columns (the sweep is not run there)."""
    if not path.is_file():
        why = f"not measured: run `{COMMAND}` (without --quick)"
        return [NAME, FIGURE, why, why, *ME_NOT_RUN]
    s = json.loads(path.read_text())
    measured, verdicts = [], []
    for controller, c in s["controllers"].items():
        label = LABELS.get(controller, controller)
        measured.append(f"{label}: stabilized " + " / ".join(_pct(e["fraction"]) for e in c["values"]))
        verdicts.append(f"{label}: {judged(c['values'])}")
    values = " / ".join(f"{v:g}" for v in s["values"])
    return [NAME, FIGURE,
            f"{s['n']} sets within +-20 % (the campaign's), L = {values}: " + "; ".join(measured)
            + f"; the theory asks L >= {s['theory']['sup']:.3g} ({'/'.join(path.parts[-3:])})",
            "; ".join(verdicts), *ME_NOT_RUN]
