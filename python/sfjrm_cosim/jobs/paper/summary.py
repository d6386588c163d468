"""results/paper/summary.md: the open choices, the claims with their numbers and verdicts on each
interface (co-simulation at h, Model Exchange) and why they differ where they do, the remedies, the
check of each co-simulation against the continuous-time loop, the sampled loop at h / 10, and how it
was run."""

from __future__ import annotations

import numpy as np

from sfjrm_cosim.jobs.paper import claims as C
from sfjrm_cosim.jobs.paper import robustness
from sfjrm_cosim.jobs.paper.claims import Analysis, fmt_time
from sfjrm_cosim.jobs.paper.runner import ME, SGN_NA
from sfjrm_cosim.jobs.paper.scenarios import CLAMPED, EPS_CLAMP, REMEDIES, THETA2_0_NORMAL_FORM, TIGHT_CLAMP

THETA1_TOL = 1e-2  # rad: two runs agree (the step table's tolerance against the reference)
REL_TOL = 0.05  # other signals: difference within 5 % of the signal's peak


def cell(value) -> str:
    """A markdown table cell: a | inside (as in |theta1|) escaped."""
    return str(value).replace("|", "\\|")


def table(header, rows):
    lines = ["| " + " | ".join(cell(c) for c in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return lines


CS_H = "co-simulation at h"
ME_COL = "Model Exchange"


def decided(c: C.Claim, analysis: Analysis) -> str:
    """The verdict, with the remedies that restore a failing clamp claim, on these runs."""
    if c.na:
        return C.verdict(None, na=c.na)
    fn = next((f for f in C.CLAMP_CLAIMS if f(analysis).name == c.name), None) if not c.holds else None
    restored = [CLAMPED[r][0] for r in REMEDIES if C.judged(fn, analysis, r).holds] if fn is not None else []
    return C.verdict(c.holds, restored)


def cs_me_difference(a: Analysis, key: str) -> float:
    """max |theta1 at h - theta1 of the continuous loop| of one scenario (inf when either failed)."""
    me = a.on(ME)
    if not (a.ok(key) and me.ok(key)):
        return np.inf
    cs, m = a.trace(key), me.trace(key)
    return float(np.abs(cs.theta1 - np.interp(cs.time, m.time, m.theta1)).max())


def why_they_differ(a: Analysis, cs: C.Claim, me: C.Claim, v_cs: str, v_me: str) -> str:
    """Empty where both interfaces give the same verdict; else why, from the runs."""
    if v_cs == v_me:
        return ""
    if me.na and me.na != SGN_NA:
        return f"{me.na}: the claim is judged on the co-simulations only"
    if me.na:
        return (f"{me.na}: sgn switches u at every communication point in co-simulation; the continuous loop "
                "slides on s = 0, which the event-locating ME master would follow only by an event at every "
                "crossing")
    failed = [k for k in cs.keys if not a.ok(k)] + [f"{k} (ME)" for k in me.keys if not a.on(ME).ok(k)]
    if failed:
        return "a run failed: " + ", ".join(failed)
    d = sorted(((cs_me_difference(a, k), k) for k in cs.keys), reverse=True)
    parts = [f"{k} (h = {a.outcome(k).step:g} s) {v:.2g} rad" for v, k in d if v > 0]
    return ("the same measures on the held-u, sampled-y loop at h and on the continuous loop (columns before) "
            "fall on either side of the claim's comparison; max |theta1_CS - theta1_ME|: " + ", ".join(parts))


def claims_rows(a: Analysis):
    rows = []
    me = a.on(ME)
    for claim, claim_me in zip(C.all_claims(a), C.all_claims(me)):
        v_cs, v_me = decided(claim, a), decided(claim_me, me)
        rows.append([claim.name, claim.figure, claim.measured, v_cs, claim_me.measured, v_me,
                     why_they_differ(a, claim, claim_me, v_cs, v_me)])
    return rows


def remedies_rows(a: Analysis):
    rows = []
    me = a.on(ME)
    for family in ["clamp10", "clamp100"] + REMEDIES:
        for fn in C.CLAMP_CLAIMS:
            claim, claim_me = C.judged(fn, a, family), C.judged(fn, me, family)
            v_cs, v_me = C.verdict(claim.holds), C.verdict(claim_me.holds, na=claim_me.na)
            rows.append([CLAMPED[family][0], claim.name, claim.measured, v_cs, claim_me.measured, v_me,
                         why_they_differ(a, claim, claim_me, v_cs, v_me)])
    return rows


def own_sfc(key: str) -> str:
    """The state-feedback run an output-feedback run is compared with (same plant and x(0))."""
    return "x0nf_sfc" if key.startswith("x0nf") else "dist_sfc" if key.startswith("dist") else "sfc"


def compare(coarse, fine):
    """max |difference| of theta1, of x2..x4 relative to their peaks in ``coarse``, and of u, at the
    points of ``coarse``; and the word for it against THETA1_TOL and REL_TOL."""
    cr, fr = coarse.trace, fine.trace

    def d(sig):
        return float(np.abs(cr[sig] - np.interp(cr.time, fr.time, fr[sig])).max())

    rel = [d(f"xi{i}") / max(coarse.peaks[f"xi{i}"], 1e-300) for i in (2, 3, 4)]
    du = d("u")
    ok_theta = d("theta1") <= THETA1_TOL
    ok_rel = all(r <= REL_TOL for r in rel)
    ok_u = du <= REL_TOL * coarse.peaks["u"]
    return d("theta1"), rel, du, ok_theta and ok_rel, ok_u


def convergence_rows(a: Analysis):
    """Each co-simulation at h against the continuous-time loop of the same scenario (ME)."""
    rows = []
    for key in sorted({k for k, _ in a.results}):
        coarse, me = a.results[(key, 1)], a.results.get((key, ME))
        if me is None:
            continue
        seconds = f"{coarse.seconds:.0f} / {me.seconds:.0f}"
        if me.na:
            rows.append([key, f"{coarse.step:g}", me.na, "", "", "", "", "",
                         "see the h / 10 table" if me.na == SGN_NA else "", seconds, ""])
            continue
        if not (coarse.ok and me.ok):
            rows.append([key, f"{coarse.step:g}", "failed: " + (coarse.error or me.error), "", "", "", "", "", "",
                         seconds, me.solver])
            continue
        dt, rel, du, ok_states, ok_u = compare(coarse, me)
        word = ("agrees" if ok_u else "theta1, x2..x4 agree; u differs by more than 5 % of its peak") if ok_states \
            else "does NOT agree"
        ref = [f"{o.reference_error:.2e}" if o.reference_error is not None else "" for o in (coarse, me)]
        sfc = own_sfc(key)
        vs_sfc = "" if key == sfc else " / ".join(
            f"{a.on(k).delta(key, against=sfc):.3g}" for k in (1, ME))
        rows.append([key, f"{coarse.step:g}", f"{dt:.2e}", " / ".join(f"{100 * r:.2g} %" for r in rel), f"{du:.3g}",
                     *ref, vs_sfc, word, seconds, me.solver])
    return rows


def fine_rows(a: Analysis):
    """The runs also co-simulated at h / 10: h against h / 10."""
    rows = []
    for (key, refine), fine in sorted(a.results.items(), key=lambda kv: (kv[0][0], str(kv[0][1]))):
        if refine != 10:
            continue
        coarse = a.results[(key, 1)]
        if not (coarse.ok and fine.ok):
            rows.append([key, f"{coarse.step:g}", f"{fine.step:g}", "failed: " + (coarse.error or fine.error),
                         "", "", "", ""])
            continue
        dt, rel, du, ok_states, ok_u = compare(coarse, fine)
        word = ("converged" if ok_u else "theta1, x2..x4 converged; u not (it switches at the step rate)"
                if "sgn" in key else "theta1, x2..x4 converged; u differs by more than 5 % of its peak") \
            if ok_states else "NOT converged"
        rows.append([key, f"{coarse.step:g}", f"{fine.step:g}", f"{dt:.2e}",
                     " / ".join(f"{100 * r:.2g} %" for r in rel), f"{du:.3g}", word,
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
         "order 3 inside the step; and the continuous loop of the Model Exchange FMUs", "both judged below"],
    ]


def write(path, a: Analysis, limits: dict, written_by: str, wall: float, workers: int, quick: bool,
          sweep_summary):
    """``written_by``: the line with the command and the job's wall time (provenance.Origin.line);
    ``sweep_summary``: the sweep's summary.json, which judges the robustness claim."""
    lines = ["# The paper's section 5, reproduced through the FMUs", "", written_by + ".", ""]
    if quick:
        lines += ["**Quick mode (smoke test): short stop time and large steps; the numbers are not the "
                  "reproduction.**", ""]
    lines += [f"Runs: wall time {wall:.0f} s with {workers} worker processes. Every scenario runs "
              f"FlexibleJointPlant.fmu and SmcHgoController.fmu over {a.stop_time:g} s through both FMI "
              "interfaces: co-simulation (python/sfjrm_cosim/masters/cosim.py) at its step h (the state-feedback "
              "runs with sat and with sgn also at h / 10), and Model Exchange, the continuous-time loop the "
              "paper simulated (python/sfjrm_cosim/masters/model_exchange.py: Radau on the 8 states, rtol 1e-9, event "
              "location at the controller's kinks; outputs at the times of the co-simulation's trace). "
              f"sgn (boundary_layer = 0) does not run in Model Exchange: {SGN_NA}, the continuous loop slides "
              "on s = 0, which an event-locating solver follows only by an event at every crossing (the "
              "master stops after max_events); its claim is judged on the co-simulations only.", "",
              "Measures: settling of theta1 = time after which |theta1| <= 1e-3 rad; of x_i (and convergence "
              "of e_i) = time after which |x_i| (|e_i|) stays within 1 % of the state-feedback run's peak of x_i; "
              "chattering = total variation of u per second, and RMS of u minus its 0.05 s moving average, "
              "over the sliding phase (from the first |s| <= 0.05 to the end); max |theta1_OFC - theta1_SFC| "
              "over the whole run.", "", "## Choices the paper leaves open", ""]
    lines += table(["choice", "paper", "used", "effect of the alternative"], choices_rows(a))
    lines += ["", "## Claims", ""]
    lines += [f"Each claim measured and judged on each interface: the co-simulations at their step h ({CS_H}) "
              f"and the continuous-time loop ({ME_COL}); the last column says why, where the two verdicts "
              "differ. The robustness claim (the last row) is judged by the campaign's sweep of the "
              "disturbance bound L (docs/campaign.md), co-simulated on the native master, which the job "
              "runs itself (robustness/sweep/).", ""]
    lines += table(["claim", "Fig.", f"measured: {CS_H}", f"verdict: {CS_H}", f"measured: {ME_COL}",
                    f"verdict: {ME_COL}", "where the verdicts differ: why"],
                   claims_rows(a) + [robustness.row(sweep_summary)])
    lines += ["", "## Remedies and the clamp +-100 (Figs. 9-16 claims re-measured; fig09b_ofc_clamp_remedies.png, "
              "figA_clamp100.png)", "",
              "Estimate limits (xi_hat_limit1..4, twice the state-feedback peaks): "
              + ", ".join(f"{k} = {v:.3g}" for k, v in limits.items())
              + f". Tighter clamp: +-{TIGHT_CLAMP:g} N.m (state feedback needs at most "
              f"{a.peak('sfc', 'u'):.3g} N.m).", ""]
    lines += table(["variant", "claim", f"measured: {CS_H}", f"verdict: {CS_H}", f"measured: {ME_COL}",
                    f"verdict: {ME_COL}", "where the verdicts differ: why"], remedies_rows(a))
    lines += ["", "## Each co-simulation at h against the continuous-time loop (Model Exchange)", "",
              f"max over the run of |co-simulation at h - Model Exchange| at the trace's points (every point of "
              f"the first 0.2 s, then every 1e-4 s); tolerance {THETA1_TOL:g} rad for theta1 and "
              f"{100 * REL_TOL:g} % of the peak for the others. 'vs reference': max |theta1 - theta1_ref| against "
              "the independent continuous-time reference (python/sfjrm_cosim/masters/reference.py, Radau, "
              "rtol 1e-10; for the scenarios marked so, not in quick mode).", ""]
    lines += table(["run", "h [s]", "theta1 [rad]", "x2 / x3 / x4 (of peak)", "u [N.m]",
                    "co-simulation vs reference [rad]", "ME vs reference [rad]",
                    "max |theta1 - theta1_SFC|, co-simulation / ME [rad]", "", "run time co-simulation / ME [s]",
                    "ME solver"], convergence_rows(a))
    lines += ["", "A run marked does NOT agree is one whose trajectory is swung far from the origin by the "
              "peaking transient (the link is knocked over or swings by radians, a motion sensitive to "
              "everything, the held u and the sampled y of co-simulation included): compare its difference "
              "from the continuous loop with its deviation from state feedback in the column after; every "
              "verdict is decided on both interfaces (the claims and remedies tables, the remedies that "
              "restore a claim included)."]
    lines += ["", "## The sampled loop at h / 10 (Figs. 6-7: sgn and sat)", "",
              "sgn does not run as the continuous loop, and its chattering is a property of the sampled loop: "
              "the two state-feedback runs of Figs. 6-7 are co-simulated at h / 10 too (same tolerances).", ""]
    lines += table(["run", "h [s]", "h/10 [s]", "theta1 [rad]", "x2 / x3 / x4 (of peak)", "u [N.m]", "",
                    "run time h + h/10 [s]"], fine_rows(a))
    lines += ["", "sgn: u switches between about +-(beta / b) around the equivalent control at every "
              "communication point once sliding, so its chattering measure scales as 1/h (compare the two "
              "steps in the claims table): it is a property of the sampled-data loop, not converged.", ""]
    path.write_text("\n".join(lines) + "\n")
    return path
