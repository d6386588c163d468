"""Do the campaign's steps decide verdicts and metrics? The first ``k`` parameter sets of the campaign
(random draws already) co-simulated at each controller's step h and at h / divisor: verdict agreement,
and the largest differences of final abs(theta1) and peak abs(u) where both runs stabilized. Writes
convergence.md and convergence.json."""

import json
from pathlib import Path

from sfjrm_cosim.jobs.campaign import driver
from sfjrm_cosim.provenance import Origin


def compare(coarse, fine, names):
    out = {}
    for name in names:
        pairs = [(c, f) for c, f in zip(coarse, fine) if c["controller"] == name]
        both = [(c, f) for c, f in pairs if c["stabilized"] and f["stabilized"]]
        out[name] = {
            "sets": len(pairs),
            "verdicts_agree": sum(c["stabilized"] == f["stabilized"] for c, f in pairs),
            "stabilized_coarse": sum(c["stabilized"] for c, _ in pairs),
            "stabilized_fine": sum(f["stabilized"] for _, f in pairs),
            "disagreeing_sets": [c["index"] for c, f in pairs if c["stabilized"] != f["stabilized"]],
            "max_diff_final_theta1": max((abs(c["final_theta1"] - f["final_theta1"]) for c, f in both), default=0.0),
            "max_diff_peak_u": max((abs(c["peak_u"] - f["peak_u"]) for c, f in both), default=0.0),
            "max_diff_peak_theta1": max((abs(c["peak_theta1"] - f["peak_theta1"]) for c, f in both), default=0.0),
        }
    return out


def run(out: Path, sets, dist: Path, stop_time: float, workers: int, scheduler, names=None, divisor=10.0,
        origin: Origin | None = None, master: str = "native"):
    origin = Origin.of(origin, "campaign --check-convergence")
    coarse_cfg = driver.configurations(dist, stop_time, names)
    fine_cfg = driver.configurations(dist, stop_time, names, step_divisor=divisor)
    coarse, info_c = driver.run(sets, coarse_cfg, stop_time, dist, workers, scheduler, master=master)
    fine, info_f = driver.run(sets, fine_cfg, stop_time, dist, workers, scheduler, master=master)
    result = compare(coarse, fine, list(coarse_cfg))
    out.mkdir(parents=True, exist_ok=True)
    (out / "convergence.json").write_text(json.dumps(
        {"sets": len(sets), "divisor": divisor, "stop_time": stop_time, "controllers": result,
         "wall_time_s": info_c["wall_time_s"] + info_f["wall_time_s"]}, indent=2) + "\n")
    lines = ["# Campaign steps: h against h / %g" % divisor, "", origin.line() + ".", "",
             f"The first {len(sets)} parameter sets of the campaign, {stop_time:g} s. Differences of the metrics "
             "are over the sets stabilized at both steps.", "",
             "| controller | h | h / %g | verdicts agree | stabilized at h / at h/%g | max diff final abs(theta1) "
             "[rad] | max diff peak abs(theta1) [rad] | max diff peak abs(u) [N.m] |" % (divisor, divisor),
             "|---|---|---|---|---|---|---|---|"]
    for name, c in result.items():
        h = coarse_cfg[name]["step"]
        lines.append(f"| {name} | {h:g} | {fine_cfg[name]['step']:g} | {c['verdicts_agree']} / {c['sets']} | "
                     f"{c['stabilized_coarse']} / {c['stabilized_fine']} | {c['max_diff_final_theta1']:.2e} | "
                     f"{c['max_diff_peak_theta1']:.2e} | {c['max_diff_peak_u']:.2e} |")
    lines += ["", "Sets whose verdict differs: " + "; ".join(
        f"{n}: {c['disagreeing_sets'] or 'none'}" for n, c in result.items()), ""]
    (out / "convergence.md").write_text("\n".join(lines))
    for line in lines[8:]:
        print(line)
    return result
