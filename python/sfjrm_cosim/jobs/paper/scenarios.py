"""The co-simulations behind the paper's section 5 and the alternatives and remedies around it.

A scenario is one closed loop at its chosen communication step h. Each scenario also runs as the continuous-time
loop through the Model Exchange FMUs (masters.model_exchange), except sgn. Each family is a set of scenarios
plotted together (one figure); `needs_limits` marks those whose controller saturates its estimates
at twice the peaks of the state-feedback run (known only once that run is done)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

# The paper's x(0) = (0.1, 0, 0, 0); the plant's Table 1 values.
THETA1_0 = 0.1
MGL_OVER_K = 1.0 * 9.8 * 1.0 / 0.3
# x(0) read as the normal-form state xi(0) = (0.1, 0, 0, 0): the link at rest with the spring holding
# it (xi3 = 0  <=>  theta2 = theta1 + (M g L / K) sin theta1; xi4 = 0 with omega1 = omega2 = 0).
THETA2_0_NORMAL_FORM = THETA1_0 + MGL_OVER_K * math.sin(THETA1_0)
TIGHT_CLAMP = 4.0  # N.m: just above the state-feedback run's peak |u| (3.44 N.m)


@dataclass(frozen=True)
class Scenario:
    key: str
    label: str
    step: float
    output_feedback: bool = True
    ctrl: dict = field(default_factory=dict, hash=False, compare=False)
    plant: dict = field(default_factory=dict, hash=False, compare=False)
    needs_limits: bool = False
    reference: bool = False  # cross-check against the continuous-time reference (not for sgn)
    eps: float | None = None
    fine: bool = False  # co-simulated at h / 10 too: what the sampled loop does as h shrinks (sgn's chattering)

    @property
    def sgn(self) -> bool:
        """boundary_layer = 0: no Model Exchange run (the continuous loop slides on s = 0, a Filippov
        solution that an event-locating solver follows only by an event at every crossing)."""
        return self.ctrl.get("boundary_layer", None) == 0.0


# Communication steps: as published (observer from 0, peaking) the trajectory is sensitive and needs
# a small step; with the remedies the step table's steps suffice. Both are checked against the
# continuous-time loop (Model Exchange).
STEP_SFC = 1e-4
STEP_PUBLISHED = {0.1: 1e-4, 0.01: 5e-5, 0.005: 2e-5, 0.001: 2e-5}
STEP_REMEDY = {0.1: 1e-4, 0.01: 1e-4, 0.001: 5e-5}
EPS_NO_CLAMP = (0.1, 0.01, 0.005)  # Fig. 8
EPS_CLAMP = (0.1, 0.01, 0.001)  # Figs. 9-16

# The paper's OFC families with the clamp (Figs. 9-16) and the variants compared with them.
CLAMPED = {
    "clamp10": ("as published: clamp +-10, observer from 0", {}, STEP_PUBLISHED, False),
    "clamp100": ("clamp +-100 (the text's value)", {"u_max": 100.0}, STEP_PUBLISHED, False),
    "init_y": ("observer started at y(0)", {"observer_init_from_y": True}, STEP_REMEDY, False),
    "limits": ("estimates saturated (2x SFC peaks)", {}, STEP_REMEDY, True),
    "init_y_limits": ("observer at y(0) + estimates saturated", {"observer_init_from_y": True}, STEP_REMEDY, True),
    "tight_clamp": (f"tighter clamp +-{TIGHT_CLAMP:g}", {"u_max": TIGHT_CLAMP}, STEP_REMEDY, False),
}
REMEDIES = ["init_y", "limits", "init_y_limits", "tight_clamp"]


def sfc(key="sfc", label="state feedback", ctrl=None, plant=None, reference=True, fine=False):
    return Scenario(key, label, STEP_SFC, output_feedback=False, ctrl=ctrl or {}, plant=plant or {},
                    reference=reference, fine=fine)


def families(quick: bool = False) -> dict[str, list[Scenario]]:
    """Every family of scenarios by name. quick: for the smoke test only (larger steps)."""
    scale = 20.0 if quick else 1.0
    fam: dict[str, list[Scenario]] = {}

    def ofc(key, label, eps, step, ctrl=None, plant=None, limits=False, reference=False):
        return Scenario(key, label, step * scale, ctrl={"eps": eps, **(ctrl or {})}, plant=plant or {},
                        needs_limits=limits, reference=reference, eps=eps)

    def scaled(s: Scenario) -> Scenario:
        return Scenario(s.key, s.label, s.step * scale, s.output_feedback, s.ctrl, s.plant, s.needs_limits,
                        s.reference, s.eps, s.fine)

    # sgn's chattering against sat's is a property of the sampled loop: both at h and h / 10.
    fam["sfc"] = [scaled(sfc(fine=True))]
    fam["sfc_sgn"] = [scaled(sfc("sfc_sgn", "state feedback, sgn (boundary_layer = 0)", {"boundary_layer": 0.0},
                                 reference=False, fine=True))]
    fam["boundary_layer"] = [scaled(sfc(f"sfc_bl{phi:g}", f"state feedback, boundary layer {phi:g}",
                                        {"boundary_layer": phi})) for phi in (0.005, 0.5)]
    fam["no_clamp"] = [ofc(f"no_clamp_eps{e:g}", f"OFC, no clamp, eps = {e:g}", e, STEP_PUBLISHED[e],
                           {"saturate": False}, reference=True) for e in EPS_NO_CLAMP]
    for name, (label, ctrl, steps, limits) in CLAMPED.items():
        fam[name] = [ofc(f"{name}_eps{e:g}", f"OFC, {label}, eps = {e:g}", e, steps[e], ctrl, limits=limits,
                         reference=name in ("clamp10", "clamp100")) for e in EPS_CLAMP]
    x0 = {"theta2_start": THETA2_0_NORMAL_FORM}
    fam["x0_normal_form"] = [scaled(sfc("x0nf_sfc", "state feedback, xi(0) = (0.1, 0, 0, 0)", plant=x0))] + [
        ofc(f"x0nf_eps{e:g}", f"OFC as published, xi(0) = (0.1, 0, 0, 0), eps = {e:g}", e, STEP_PUBLISHED[e],
            plant=x0) for e in EPS_CLAMP]
    dist = {"d_amplitude": 0.05}
    fam["disturbance"] = [
        scaled(sfc("dist_sfc", "state feedback, d = 0.05 sin(2t) N.m", plant=dist)),
        ofc("dist_published", "OFC as published, eps = 0.01, d = 0.05 sin(2t)", 0.01, STEP_PUBLISHED[0.01], plant=dist),
        ofc("dist_remedies", "OFC, observer at y(0) + estimates saturated, eps = 0.01, d = 0.05 sin(2t)", 0.01,
            STEP_REMEDY[0.01], {"observer_init_from_y": True}, plant=dist, limits=True),
    ]
    return fam
