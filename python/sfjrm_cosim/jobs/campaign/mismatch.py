"""Why parameter sets fail: the gravity torque the controller cancels with its nominal M L.

In the normal form (eqs 16-21) the leading term of F is -(M g L / I)(K / J) sin xi1 = -b M g L sin xi1
(b = K / (I J)). With the plant's true b_p and the law of eq 28 built on the nominal model, the
sliding variable obeys, near rest (xi2, xi3, xi4 small),

    s' ~ -b_p g (M_p L_p - M_n L_n) sin xi1 + b_p d - (b_p / b_n) beta sw(s),

so, divided by b_p, sliding is kept only while the gravity-torque error plus the disturbance stays
below beta / b_n (= 15 / 75 = 0.2 N.m with the defaults):

    |g (M_p L_p - M_n L_n) sin theta1 + d| < beta / b_n.

In this leading term only the product M L enters. Nominal state feedback swings from theta1 = 0.1 to
0.40 rad before it settles; there, |sin theta1| = 0.39 and the condition holds for
|M_p L_p - M_n L_n| < 0.2 / (9.8 x 0.39) = 0.052 (less the disturbance's share).

It is a leading-order predictor, not a bound: it drops (1 - b_p / b_n)(c1 xi2 + c2 xi3 + c3 xi4) and the
K, I, J-dependent rest of F - F_n, which are of the same size along the transient (xi3 ~ 2 rad/s2,
xi4 ~ 5 rad/s3 at the swing), so b_p / b_n also decides, within a gravity_ratio bin (the campaign's
summary counts both).
"""

import math

from sfjrm_cosim.jobs.campaign.sampling import NOMINAL
from sfjrm_cosim.masters.reference import CTRL_DEFAULTS

G = CTRL_DEFAULTS["g"]
BETA = CTRL_DEFAULTS["disturbance_bound"] + CTRL_DEFAULTS["reaching_gain"]  # the controller's beta
NOMINAL_PEAK_THETA1 = 0.40  # peak |theta1| of nominal state feedback from theta1 = 0.1 (README)


def b(p):
    return p["K"] / (p["I"] * p["J"])


def ml_ratio(p):
    """M_p L_p / (M_n L_n)."""
    return p["M"] * p["L"] / (NOMINAL["M"] * NOMINAL["L"])


def torque_margin(beta=BETA):
    """beta / b_n: the torque the switching term can dominate [N.m]."""
    return beta / b(NOMINAL)


def gravity_ratio(p, theta1=NOMINAL_PEAK_THETA1, beta=BETA):
    """(|g (M_p L_p - M_n L_n) sin theta1| + d_amplitude) / (beta / b_n): above 1, sliding is lost
    at theta1."""
    dml = p["M"] * p["L"] - NOMINAL["M"] * NOMINAL["L"]
    return (abs(G * dml * math.sin(theta1)) + p.get("d_amplitude", 0.0)) / torque_margin(beta)
