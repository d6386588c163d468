"""results/paper/summary.md: the open choices, the claims with their numbers and verdicts, the
remedies, the convergence check (h against h / 10) and how it was run."""

from __future__ import annotations

import numpy as np

from sfjrm_cosim.paper import claims as C
from sfjrm_cosim.paper import robustness
from sfjrm_cosim.paper.claims import Analysis, fmt_time
from sfjrm_cosim.paper.scenarios import CLAMPED, EPS_CLAMP, REMEDIES, THETA2_0_NORMAL_FORM, TIGHT_CLAMP

THETA1_TOL = 1e-2  # rad: h and h / 10 agree (the step table's tolerance against the reference)
REL_TOL = 0.05  # other signals: difference within 5 % of the signal's peak


def cell(value) -> str:
    """A markdown table cell: a | inside (as in |theta1|) escaped."""
    return str(value).replace("|", "\\|")


def table(header, rows):
    lines = ["| " + " | ".join(cell(c) for c in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return lines


def fine(a: Analysis) -> Analysis:
    """The same measures on the runs at h / 10."""
    return Analysis(a.results, a.stop_time, refine=10)


def claims_rows(a: Analysis):
    rows = []
    af = fine(a)
    for claim, claim_fine in zip(C.all_claims(a), C.all_claims(af)):
        def decided(c, analysis):
            """The verdict, with the remedies that restore a failing clamp claim, on these runs."""
            fn = next((f for f in C.CLAMP_CLAIMS if f(analysis).name == c.name), None) if not c.holds else None
            restored = [CLAMPED[r][0] for r in REMEDIES if fn(analysis, r).holds] if fn is not None else []
            return C.verdict(c.holds, restored)

        at_h, at_fine = decided(claim, a), decided(claim_fine, af)
        rows.append([claim.name, claim.figure, claim.measured, at_h, "same" if at_fine == at_h else at_fine])
    return rows


def remedies_rows(a: Analysis):
    rows = []
    af = fine(a)
    for family in ["clamp10", "clamp100"] + REMEDIES:
        for fn in C.CLAMP_CLAIMS:
            claim, claim_fine = fn(a, family), fn(af, family)
            rows.append([CLAMPED[family][0], claim.name, claim.measured, C.verdict(claim.holds),
                         "same" if claim_fine.holds == claim.holds else C.verdict(claim_fine.holds)])
    return rows


def own_sfc(key: str) -> str:
    """The state-feedback run an output-feedback run is compared with (same plant and x(0))."""
    return "x0nf_sfc" if key.startswith("x0nf") else "dist_sfc" if key.startswith("dist") else "sfc"


def convergence_rows(a: Analysis):
    rows = []
    for (key, refine), fine in sorted(a.results.items()):
        if refine != 10:
            continue
        coarse = a.results[(key, 1)]
        if coarse.error or fine.error:
            rows.append([key, f"{coarse.step:g}", f"{fine.step:g}", "failed: " + (coarse.error or fine.error),
                         "", "", "", "", "", ""])
            continue
        cr, fr = coarse.trace, fine.trace

        def d(sig):
            return float(np.abs(cr[sig] - np.interp(cr.time, fr.time, fr[sig])).max())

        rel = [d(f"xi{i}") / max(coarse.peaks[f"xi{i}"], 1e-300) for i in (2, 3, 4)]
        du = d("u")
        ok_theta = d("theta1") <= THETA1_TOL
        ok_rel = all(r <= REL_TOL for r in rel)
        ok_u = du <= REL_TOL * coarse.peaks["u"]
        if ok_theta and ok_rel and ok_u:
            word = "converged"
        elif ok_theta and ok_rel:
            word = "theta1, x2..x4 converged; u not (it switches at the step rate)" if "sgn" in key else \
                "theta1, x2..x4 converged; u differs by more than 5 % of its peak"
        else:
            word = "NOT converged"
        ref = f"{coarse.reference_error:.2e}" if coarse.reference_error is not None else ""
        sfc = own_sfc(key)
        vs_sfc = "" if key == sfc else " / ".join(
            f"{Analysis(a.results, a.stop_time, k).delta(key, against=sfc):.3g}" for k in (1, 10))
        rows.append([key, f"{coarse.step:g}", f"{fine.step:g}", f"{d('theta1'):.2e}",
                     " / ".join(f"{100 * r:.2g} %" for r in rel), f"{du:.3g}", ref, vs_sfc, word,
                     f"{coarse.seconds + fine.seconds:.0f}"])
    return rows


def choices_rows(a: Analysis):
    bl = {phi: k for phi, k in ((0.0, "sfc_sgn"), (0.005, "sfc_bl0.005"), (0.05, "sfc"), (0.5, "sfc_bl0.5"))}
    bl_eff = "; ".join(
        f"phi = {phi:g}: theta1 settles at {fmt_time(a.settling(k))}, TV(u) {a.outcome(k).chatter['tv_rate']:.3g} N.m/s, "
        f"max |theta1 - theta1(phi=0.05)| {a.delta(k):.2g} rad" for phi, k in bl.items() if a.ok(k))
    c100 = " / ".join(f"{a.delta(f'clamp100_eps{e:g}'):.3g}" for e in EPS_CLAMP)
    c10 = " / ".join(f"{a.delta(f'clamp10_eps{e:g}'):.3g}" for e in EPS_CLAMP)
    x0 = " / ".join(f"{a.delta(f'x0nf_eps{e:g}', against='x0nf_sfc'):.3g}" for e in EPS_CLAMP)
    nf_settle = fmt_time(a.settling("x0nf_sfc", 1, "x0nf_sfc"))
    dist_tail = {}
    for k in ("dist_sfc", "dist_published", "dist_remedies"):
        if a.ok(k):
            r = a.trace(k)
            dist_tail[k] = float(np.abs(r.theta1[r.time >= 0.5 * r.time[-1]]).max())
    dist = (f"max |theta1| over the second half: SFC {dist_tail.get('dist_sfc', np.inf):.2g} rad, OFC as published "
            f"{dist_tail.get('dist_published', np.inf):.2g} rad, OFC with y(0) + estimate limits "
            f"{dist_tail.get('dist_remedies', np.inf):.2g} rad; max |theta1_OFC - theta1_SFC| "
            f"{a.delta('dist_published', against='dist_sfc'):.3g} / {a.delta('dist_remedies', against='dist_sfc'):.3g} rad")
    eps_s = " / ".join(f"{e:g}" for e in EPS_CLAMP)
    return [
        ["boundary-layer width phi of sat(s/phi)", "not given", "0.05 rad/s3 (controller default)", bl_eff],
        ["clamp level", "+-100 in the text, +-10 for Fig. 9", "+-10 for Figs. 9-16 (the figure's caption)",
         f"max |theta1_OFC - theta1_SFC|, eps {eps_s}: +-10: {c10} rad; +-100: {c100} rad (figA_clamp100.png)"],
        ["x(0)", "x(0) = (0.1, 0, 0, 0), x not named", "physical z(0): theta1 = 0.1 rad, the rest 0 (plant default)",
         f"as normal-form xi(0) (theta2(0) = {THETA2_0_NORMAL_FORM:.4g} rad): SFC settles at {nf_settle}; "
         f"max |theta1_OFC - theta1_SFC|, eps {eps_s}: {x0} rad (figA_x0_normal_form.png)"],
        ["disturbance", "'time-dependent matched disturbance', form and size not given", "none in Figs. 4-16",
         f"d = 0.05 sin(2t) N.m (within disturbance_bound 5 = b x 0.0667 N.m): {dist} (figA_disturbance.png)"],
        ["parameter variation +-20 %", "used for robustness, not said which figure", "none: plant = controller's nominal model",
         "the campaign over parameter variations is a separate job"],
        ["Figs. 6-7 (sgn vs sat)", "not said which feedback", "state feedback", "sgn chattering at the step rate"],
        ["x2..x4 in Figs. 5, 10-16", "x, not named", "normal form xi2..xi4 (link rate, acceleration, jerk)",
         "the observer estimates xi, so e_i = xi_i - xi_hat_i is defined only there; xi1 = theta1, xi2 = omega1"],
        ["observer initial state", "0", "0 (peaking from y(0) - xi_hat1(0) = 0.1)", "observer_init_from_y: see remedies"],
        ["co-simulation", "Simulink, continuous", "fmpy master, Gauss-Seidel, u held over h, y extrapolated with "
         "order 3 inside the step", "steps and their check below"],
    ]


def write(path, a: Analysis, limits: dict, written_by: str, wall: float, workers: int, quick: bool,
          sweep_summary=robustness.SWEEP_SUMMARY):
    """``written_by``: the line with the command and the job's wall time (provenance.Origin.line);
    ``sweep_summary``: the campaign sweep's summary.json, which judges the robustness claim."""
    lines = ["# The paper's section 5, reproduced through the FMUs", "", written_by + ".", ""]
    if quick:
        lines += ["**Quick mode (smoke test): short stop time and large steps; the numbers are not the "
                  "reproduction.**", ""]
    lines += [f"Co-simulations: wall time {wall:.0f} s with {workers} worker processes. Every run is a "
              f"co-simulation of FlexibleJointPlant.fmu and SmcHgoController.fmu over {a.stop_time:g} s "
              "(python/sfjrm_cosim/master.py), at its step h and again at h / 10.", "",
              "Measures: settling of theta1 = time after which |theta1| <= 1e-3 rad; of x_i (and convergence "
              "of e_i) = time after which |x_i| (|e_i|) stays within 1 % of the state-feedback run's peak of x_i; "
              "chattering = total variation of u per second, and RMS of u minus its 0.05 s moving average, "
              "over the sliding phase (from the first |s| <= 0.05 to the end); max |theta1_OFC - theta1_SFC| "
              "over the whole run.", "", "## Choices the paper leaves open", ""]
    lines += table(["choice", "paper", "used", "effect of the alternative"], choices_rows(a))
    lines += ["", "## Claims", ""]
    lines += ["Measured on the runs at their step h; the last column: the verdict from the same runs at h / 10. "
              "The robustness claim (the last row) is judged by the campaign's sweep of the disturbance bound L "
              "(docs/campaign.md).", ""]
    lines += table(["claim", "Fig.", "measured", "verdict", "at h / 10"],
                   claims_rows(a) + [robustness.row(sweep_summary)])
    lines += ["", "## Remedies and the clamp +-100 (Figs. 9-16 claims re-measured; fig09b_ofc_clamp_remedies.png, "
              "figA_clamp100.png)", "",
              "Estimate limits (xi_hat_limit1..4, twice the state-feedback peaks): "
              + ", ".join(f"{k} = {v:.3g}" for k, v in limits.items())
              + f". Tighter clamp: +-{TIGHT_CLAMP:g} N.m (state feedback needs at most "
              f"{a.peak('sfc', 'u'):.3g} N.m).", ""]
    lines += table(["variant", "claim", "measured", "verdict", "at h / 10"], remedies_rows(a))
    lines += ["", "## Convergence: each run at h and at h / 10", "",
              f"max over the run of |difference| at the common points (every point of the first 0.2 s, then "
              f"every 1e-4 s); tolerance {THETA1_TOL:g} rad for theta1 and {100 * REL_TOL:g} % of the peak for the "
              "others. 'vs reference': max |theta1 - theta1_ref| at h against the continuous-time reference "
              "(python/sfjrm_cosim/closed_loop_reference.py, Radau, rtol 1e-10; not for sgn, and not in quick mode).", ""]
    lines += table(["run", "h [s]", "h/10 [s]", "theta1 [rad]", "x2 / x3 / x4 (of peak)", "u [N.m]",
                    "vs reference [rad]", "max |theta1 - theta1_SFC| at h / h/10 [rad]", "", "run time h + h/10 [s]"],
                   convergence_rows(a))
    lines += ["", "A run marked NOT converged is one whose trajectory is swung far from the origin by the "
              "peaking transient (the link is knocked over or swings by radians, a motion sensitive to "
              "everything, the step included): compare its h vs h/10 difference with its deviation from "
              "state feedback in the column before; every verdict is decided again on the h / 10 runs (the "
              "last column of the claims and remedies tables, the remedies that restore a claim included)."]
    lines += ["", "sgn: u switches between about +-(beta / b) around the equivalent control at every "
              "communication point once sliding, so its chattering measure scales as 1/h (compare the two "
              "steps in the claims table): it is a property of the sampled-data loop, not converged.", ""]
    path.write_text("\n".join(lines) + "\n")
    return path
