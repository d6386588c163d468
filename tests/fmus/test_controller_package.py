"""The packed SmcHgoController.fmu: its variables against the interface spec (docs: shared spec
interface.md, "Controller: SmcHgoController"), the declared ModelStructure of both FMUs, and the direct
feedthrough those declarations claim, observed on live instances. Validity and layout of both FMUs are
in test_fmu_package.py."""

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest

from controller_io import XI, XI_HAT, nominal_u

REFERENCE = ("theta1_ref", "theta1_ref_d1", "theta1_ref_d2", "theta1_ref_d3", "theta1_ref_d4")


# The spec's table, by hand: name -> (type, causality, variability, start, unit, min, max).
# start None = no start value (calculated); unit None = dimensionless (no unit attribute).
P, CP, IN, OUT = "parameter", "calculatedParameter", "input", "output"
FIXED, CONT = "fixed", "continuous"
XI_UNITS = ("rad", "rad/s", "rad/s2", "rad/s3")
SPEC = {
    "M": ("Real", P, FIXED, 1.0, "kg", None, None),
    "L": ("Real", P, FIXED, 1.0, "m", None, None),
    "g": ("Real", P, FIXED, 9.8, "m/s2", None, None),
    "K": ("Real", P, FIXED, 0.3, "N.m/rad", None, None),
    "I": ("Real", P, FIXED, 0.5, "kg.m2", None, None),
    "J": ("Real", P, FIXED, 0.008, "kg.m2", None, None),
    "c1": ("Real", P, FIXED, 6.0, None, None, None),
    "c2": ("Real", P, FIXED, 11.0, None, None, None),
    "c3": ("Real", P, FIXED, 6.0, None, None, None),
    "reaching_gain": ("Real", P, FIXED, 10.0, "rad/s4", None, None),
    "disturbance_bound": ("Real", P, FIXED, 5.0, "rad/s4", None, None),
    "beta": ("Real", CP, FIXED, None, "rad/s4", None, None),
    "b": ("Real", CP, FIXED, None, "rad/(s4.N.m)", None, None),
    "boundary_layer": ("Real", P, FIXED, 0.05, "rad/s3", 0.0, None),
    "saturate": ("Boolean", P, FIXED, True, None, None, None),
    "u_max": ("Real", P, FIXED, 10.0, "N.m", None, None),
    "output_feedback": ("Boolean", P, FIXED, True, None, None, None),
    "eps": ("Real", P, FIXED, 0.01, "s", None, None),
    "alpha1": ("Real", P, FIXED, 4.0, None, None, None),
    "alpha2": ("Real", P, FIXED, 6.0, None, None, None),
    "alpha3": ("Real", P, FIXED, 4.0, None, None, None),
    "alpha4": ("Real", P, FIXED, 1.0, None, None, None),
    **{f"xi_hat{k}_start": ("Real", P, FIXED, 0.0, XI_UNITS[k - 1], None, None) for k in range(1, 5)},
    "observer_init_from_y": ("Boolean", P, FIXED, False, None, None, None),
    **{f"xi_hat_limit{k}": ("Real", P, FIXED, 0.0, XI_UNITS[k - 1], 0.0, None) for k in range(1, 5)},
    "y_extrapolation_order": ("Integer", P, FIXED, 3, None, 0, 3),
    "y": ("Real", IN, CONT, 0.0, "rad", None, None),
    **{f"xi{k}": ("Real", IN, CONT, 0.0, XI_UNITS[k - 1], None, None) for k in range(1, 5)},
    # Tracking: the reference r and its derivatives r', ..., r''''.
    "theta1_ref": ("Real", IN, CONT, 0.0, "rad", None, None),
    **{f"theta1_ref_d{k}": ("Real", IN, CONT, 0.0, (XI_UNITS[1:] + ("rad/s4",))[k - 1], None, None)
       for k in range(1, 5)},
    "u": ("Real", OUT, CONT, None, "N.m", None, None),
    "u_smc": ("Real", OUT, CONT, None, "N.m", None, None),
    "s": ("Real", OUT, CONT, None, "rad/s3", None, None),
    **{f"xi_hat{k}": ("Real", OUT, CONT, None, XI_UNITS[k - 1], None, None) for k in range(1, 5)},
    # Model exchange: the derivatives of the states xi_hat1..xi_hat4 (spec, section Model Exchange).
    **{f"der(xi_hat{k})": ("Real", "local", CONT, None, (XI_UNITS[1:] + ("rad/s4",))[k - 1], None, None)
       for k in range(1, 5)},
}

# SI base-unit exponents of every unit the table uses, worked out by hand (N = kg m s-2).
BASE_UNITS = {
    "kg": {"kg": 1},
    "m": {"m": 1},
    "s": {"s": 1},
    "m/s2": {"m": 1, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "rad/s3": {"rad": 1, "s": -3},
    "rad/s4": {"rad": 1, "s": -4},
    "rad/(s4.N.m)": {"rad": 1, "kg": -1, "m": -2, "s": -2},  # rad s-4 / (kg m2 s-2)
}
BASE_NAMES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
DEG = 180.0 / math.pi


@pytest.fixture(scope="module")
def xml_root(controller_fmu):
    with zipfile.ZipFile(controller_fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def scalar_variables(root):
    """name -> (ScalarVariable element, its type element), in document order."""
    out = {}
    for sv in root.find("ModelVariables"):
        (typed,) = list(sv)
        out[sv.get("name")] = (sv, typed)
    return out


def parse_start(kind, text):
    if text is None:
        return None
    if kind == "Boolean":
        assert text in ("true", "false", "1", "0"), text
        return text in ("true", "1")
    if kind == "Integer":
        return int(text)
    return float(text)


def test_co_simulation_capabilities(xml_root):
    cs = xml_root.find("CoSimulation")
    assert xml_root.get("fmiVersion") == "2.0"
    assert cs.get("modelIdentifier") == "SmcHgoController"
    assert cs.get("canInterpolateInputs") == "true"  # the spec's coupling section relies on it
    assert cs.get("canHandleVariableCommunicationStepSize") == "true"


def test_variable_names_are_exactly_the_spec_table(xml_root):
    names = list(scalar_variables(xml_root))
    assert len(names) == len(set(names)), "duplicate variable names"
    assert set(names) - set(SPEC) == set(), "variables not in the spec's table"
    assert set(SPEC) - set(names) == set(), "spec variables missing"


@pytest.mark.parametrize("name", list(SPEC))
def test_variable_matches_the_spec(xml_root, name):
    found = scalar_variables(xml_root)
    assert name in found, f"{name} missing"
    sv, typed = found[name]
    kind, causality, variability, start, unit, lo, hi = SPEC[name]
    assert typed.tag == kind
    assert sv.get("causality", "local") == causality
    assert sv.get("variability", "continuous") == variability
    got_start = parse_start(kind, typed.get("start"))
    if start is None:
        assert got_start is None, f"{name} has start={typed.get('start')!r}, the spec gives none"
    else:
        assert got_start == start, f"{name}: start {got_start!r}, spec {start!r}"
    assert typed.get("unit") == unit
    assert parse_start(kind, typed.get("min")) == lo
    assert parse_start(kind, typed.get("max")) == hi


def test_value_references_are_unique_per_type(xml_root):
    seen = {}
    for name, (sv, typed) in scalar_variables(xml_root).items():
        key = (typed.tag, int(sv.get("valueReference")))
        assert key not in seen, f"{name} and {seen[key]} share {key}"
        seen[key] = name


def test_units_are_declared_with_their_base_units(xml_root):
    declared = {u.get("name"): u for u in xml_root.find("UnitDefinitions")}
    used = {spec[4] for spec in SPEC.values() if spec[4] is not None}
    assert used <= set(declared), f"units used but not declared: {used - set(declared)}"
    for name in used:
        (base,) = declared[name].findall("BaseUnit")
        exponents = {k: int(base.get(k, "0")) for k in BASE_NAMES}
        expected = {k: BASE_UNITS[name].get(k, 0) for k in BASE_NAMES}
        assert exponents == expected, f"unit {name}: base {exponents}, expected {expected}"
        assert float(base.get("factor", "1")) == 1.0 and float(base.get("offset", "0")) == 0.0


def test_display_units_are_declared_degrees(xml_root):
    units = {u.get("name"): u for u in xml_root.find("UnitDefinitions")}
    with_display = 0
    for name, (sv, typed) in scalar_variables(xml_root).items():
        display = typed.get("displayUnit")
        if display is None:
            continue
        with_display += 1
        offered = {d.get("name"): d for d in units[typed.get("unit")].findall("DisplayUnit")}
        assert display in offered, f"{name}: displayUnit {display} not declared for {typed.get('unit')}"
        assert display == "deg"
        assert float(offered[display].get("factor")) == pytest.approx(DEG, rel=1e-15)
    assert with_display > 0, "no angle carries displayUnit deg"


def dependencies(md, unknowns="outputs"):
    return {u.variable.name: sorted(d.name for d in u.dependencies) for u in getattr(md, unknowns)}


def inputs_of(md, deps):
    """The inputs among dependencies (the knowns also hold the continuous states, for model exchange)."""
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    return {name: [d for d in ds if d in inputs] for name, ds in deps.items()}


def test_controller_model_structure(controller_md):
    deps = dependencies(controller_md)
    assert sorted(deps) == sorted(("u", "u_smc", "s") + XI_HAT), "ModelStructure/Outputs are not the outputs"
    for name in ("u", "u_smc", "s"):
        # the inputs xi (state feedback) or the states xi_hat (output feedback), and the reference;
        # never y
        assert deps[name] == sorted(XI + XI_HAT + REFERENCE), f"{name} depends on {deps[name]}"
    for name in XI_HAT:
        assert deps[name] == [name], f"{name} depends on {deps[name]}"
    der = dependencies(controller_md, "derivatives")
    # eqs 35-38: xi_hat_i' = xi_hat_(i+1) + H_i (y - xi_hat1); xi_hat4' also F(xi_hat) + b u
    for i in range(1, 4):
        assert der[f"der(xi_hat{i})"] == sorted(["y", "xi_hat1", f"xi_hat{i + 1}"])
    assert der["der(xi_hat4)"] == sorted(["y", *XI, *XI_HAT, *REFERENCE])  # through u


def test_plant_model_structure(plant_md):
    deps = dependencies(plant_md)
    states = ("theta1", "omega1", "theta2", "omega2")
    assert sorted(deps) == sorted(states + XI + ("d",))
    for name, inputs in inputs_of(plant_md, deps).items():
        want = ["tau_d"] if name == "d" else []
        assert inputs == want, f"{name} depends on the inputs {inputs} (the plant has no direct feedthrough)"
    # On the states: each state itself, and xi = T(z) as eqs 12-15 say.
    for name in states:
        assert deps[name] == [name]
    assert deps["xi1"] == ["theta1"] and deps["xi2"] == ["omega1"]
    assert deps["xi3"] == ["theta1", "theta2"] and deps["xi4"] == sorted(["theta1", "omega1", "omega2"])
    der = dependencies(plant_md, "derivatives")
    assert der == {"der(theta1)": ["omega1"], "der(omega1)": ["theta1", "theta2"], "der(theta2)": ["omega2"],
                   "der(omega2)": sorted(["tau", "tau_d", "theta1", "theta2"])}


# --- the claims, observed ---------------------------------------------------------------------

SFC_STATE = {"xi1": 0.08, "xi2": -0.05, "xi3": 0.3, "xi4": -1.72}  # s = 0.01: inside the boundary layer


def test_state_feedback_u_follows_xi4_at_once(controller):
    controller.initialize(output_feedback=False, y=SFC_STATE["xi1"], **SFC_STATE)
    controller.step(0.0, 1e-3)
    before = controller.get("u", "u_smc", "s")
    xi = dict(SFC_STATE, xi4=SFC_STATE["xi4"] + 0.01)
    controller.set(xi4=xi["xi4"])  # no doStep
    after = controller.get("u", "u_smc", "s")
    assert after[2] - before[2] == pytest.approx(0.01, rel=1e-9), "s did not change by the change of xi4"
    assert after[0] != before[0], "u did not change with xi4 before a doStep"
    expected = nominal_u([xi[n] for n in XI])
    assert after == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert abs(after[0]) < 10.0, "the case is meant to be unclamped"


@pytest.mark.parametrize("output_feedback", [False, True], ids=["SFC", "OFC"])
def test_y_does_not_change_u_before_a_step(make_controller, output_feedback):
    c, twin = make_controller(), make_controller()
    for x in (c, twin):
        x.initialize(output_feedback=output_feedback, y=0.1, **SFC_STATE)
        x.step(0.0, 1e-3)
    before = c.get("u", "u_smc", "s", *XI_HAT)
    c.set(y=0.5)
    assert list(c.get("u", "u_smc", "s", *XI_HAT)) == list(before), "y fed through before a doStep"
    # Control: y does reach u, through the observer, once a step is taken (OFC).
    for x in (c, twin):
        x.step(1e-3, 1e-3)
    if output_feedback:
        # (u_smc: u itself may sit at the clamp in both)
        assert c.get("u_smc")[0] != twin.get("u_smc")[0], "y never affects u: the check above proves nothing"
    assert c.get("xi_hat1")[0] != twin.get("xi_hat1")[0], "the observer ignores y"


def test_output_feedback_ignores_the_xi_inputs(controller):
    controller.initialize(output_feedback=True, y=0.1)
    controller.step(0.0, 1e-3)
    before = controller.get("u", "u_smc", "s", *XI_HAT)
    controller.set(**SFC_STATE)
    assert list(controller.get("u", "u_smc", "s", *XI_HAT)) == list(before)


def test_state_feedback_xi_does_not_reach_the_estimates(controller):
    controller.initialize(output_feedback=False, y=0.1, **SFC_STATE)
    controller.step(0.0, 1e-3)
    before = controller.get(*XI_HAT)
    controller.set(xi1=0.2, xi2=0.1, xi3=-0.4, xi4=0.5, y=0.3)
    assert list(controller.get(*XI_HAT)) == list(before)


def test_plant_has_no_direct_feedthrough_but_d_follows_tau_d(plant):
    plant.initialize(d_amplitude=0.02)
    plant.step(0.0, 1e-3)
    states = ("theta1", "omega1", "theta2", "omega2") + XI
    before = plant.get(*states, "d")
    plant.set(tau=0.7, tau_d=0.0)
    assert list(plant.get(*states, "d")) == list(before), "tau = 0.7 (tau_d unchanged) changed an output"
    plant.set(tau_d=0.25)
    after = plant.get(*states, "d")
    assert list(after[:-1]) == list(before[:-1]), "tau_d changed a state output before a doStep"
    assert after[-1] - before[-1] == pytest.approx(0.25, rel=1e-12), "d does not follow tau_d at once"


def knowns(md):
    """What an initial unknown may depend on: inputs and parameters with initial = exact."""
    return {v.name for v in md.modelVariables
            if v.causality == "input" or (v.causality == "parameter" and v.initial in (None, "exact"))}


def test_initial_unknowns_are_the_outputs_calculated_parameters_and_derivatives(request, model):
    md = request.getfixturevalue(f"{model}_md")
    unknowns = {u.variable.name for u in md.initialUnknowns}
    computed = {v.name for v in md.modelVariables
                if v.causality in ("output", "calculatedParameter") or v.derivative is not None}
    assert unknowns == computed
    allowed = knowns(md)
    for u in md.initialUnknowns:
        assert {d.name for d in u.dependencies or []} <= allowed, u.variable.name


def test_plant_initial_dependencies_follow_eqs_12_to_15(plant_md):
    """At initialization the outputs follow from the *_start parameters: theta1 = xi1 from theta1_start,
    xi3 (eq 14) from M, L, g, K, I and both angles, xi4 (eq 15) from M, L, g, K, I, theta1 and both rates,
    d from tau_d and the built-in sinusoid's parameters."""
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in plant_md.initialUnknowns}
    params = {"M", "L", "g", "K", "I"}
    assert deps["theta1"] == deps["xi1"] == {"theta1_start"}
    assert deps["omega1"] == deps["xi2"] == {"omega1_start"}
    assert deps["theta2"] == {"theta2_start"} and deps["omega2"] == {"omega2_start"}
    assert deps["xi3"] == params | {"theta1_start", "theta2_start"}
    assert deps["xi4"] == params | {"theta1_start", "omega1_start", "omega2_start"}
    assert deps["d"] == {"tau_d", "d_amplitude", "d_frequency"}
