"""dist/SfjrmClosedLoop.ssp: its structure and bindings, its schema validity, and runs of it in two
SSP importers, fmpy.ssp.simulate_ssp (FMPy 0.3.32) and libcosim's SSP loader (libcosimpy 0.0.6),
against the project's master (sfjrm_cosim.masters.cosim.cosimulate, Gauss-Seidel plant -> controller -> plant).

What each importer does with the SSD (read in their sources):

* fmpy.ssp.simulate_ssp (fmpy/ssp/simulation.py) does not apply the SSD's ParameterBindings: it only
  applies a ``parameter_set`` argument whose names are "<component>.<variable>", and it sets a
  Boolean with ``value != 0.0``, which is true for the strings "true" and "false" alike. It ignores
  the DefaultExperiment (stop time 1 s and step stop / 100 unless given). So the test reads the
  bindings with fmpy's own SSD parser (read_ssd), prefixes the names and converts the Boolean
  literals, and passes the step and stop time. Its loop is Jacobi with every connector value
  starting at 0: no input is set in initialization, the first step runs with y = 0 and tau = 0, and
  from then on each FMU gets the other's output read after the previous step. Row j of its result
  holds the outputs after step j (time t_j + h) labelled t_j; time advances by += h, so it may take
  one step more than stop / h.
* libcosim (ssp_parser.cpp, ssp_loader.cpp) reads inline ParameterValues of Components (not of the
  System), matching the literal prefixes ssd/ssc/ssv, and applies them as initial values; its step is
  the DefaultExperiment's com.opensimulationplatform FixedStepAlgorithm annotation. Its coupling is
  the fixed-step Jacobi scheme of test_libcosim.py, with the connections resolved in initialization
  mode: the first step already uses y = theta1(0), so in output feedback it computes what the
  Gauss-Seidel master computes.
"""

import io
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import ParameterSet, read_ssd
from lxml import etree

from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate

HERE = Path(__file__).resolve().parents[1] / "support"
RESULTS = HERE.parents[1] / "results" / "ssp_comparison.md"
SSP = "SfjrmClosedLoop.ssp"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
SCHEMA_DIR = Path(read_ssd.__code__.co_filename).parent / "schema"
COMPONENTS = {"plant": "FlexibleJointPlant", "controller": "SmcHgoController"}
STEP = 1e-4
STOP = 1.0
# The paper's default case (README, interface spec "Paper defaults"): output feedback, eps = 0.01,
# clamp +-10 N.m, x(0) = (0.1, 0, 0, 0), observer started at 0 without the remedies.
SCENARIO = {
    "plant": {"theta1_start": 0.1, "omega1_start": 0.0, "theta2_start": 0.0, "omega2_start": 0.0,
              "d_amplitude": 0.0},
    "controller": {"output_feedback": True, "eps": 0.01, "saturate": True, "u_max": 10.0,
                   "xi_hat1_start": 0.0, "xi_hat2_start": 0.0, "xi_hat3_start": 0.0, "xi_hat4_start": 0.0,
                   "observer_init_from_y": False, "xi_hat_limit1": 0.0, "xi_hat_limit2": 0.0,
                   "xi_hat_limit3": 0.0, "xi_hat_limit4": 0.0},
}
# Another scenario, bound in a copy of the SSD, to show each importer reads every binding form.
OTHER = {"plant": {"theta1_start": 0.2, "K": 0.36},
         "controller": {"eps": 0.1, "observer_init_from_y": True, "y_extrapolation_order": 2}}
# Same binaries on the same values: only the time grids' last bits differ.
TOL = 1e-9


def ssp_fixtures(archive, path_name, root_name):
    """The module fixtures `path_name`, dist/<archive> (failing where it was not built), and
    `root_name`, the root of its SystemStructure.ssd."""

    @pytest.fixture(scope="module", name=path_name)
    def path(request):
        path = Path(request.config.getoption("--dist-dir")).resolve() / archive
        if not path.is_file():
            pytest.fail(f"{path} does not exist: run `cargo xtask dist` first", pytrace=False)
        return path

    @pytest.fixture(scope="module", name=root_name)
    def root(request):
        with zipfile.ZipFile(request.getfixturevalue(path_name)) as zf:
            return etree.fromstring(zf.read("SystemStructure.ssd"))

    return path, root


ssp_path, ssd_root = ssp_fixtures(SSP, "ssp_path", "ssd_root")


def typed(kind, text):
    """A parameter value of the SSD as a Python value."""
    if kind == "Boolean":
        assert text in ("true", "false"), text
        return text == "true"
    return int(text) if kind == "Integer" else float(text)


def bindings(root):
    """{component: {name: (type, value, unit)}} from the inline ParameterSets."""
    out = {}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        found = out.setdefault(comp.get("name"), {})
        for p in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                              "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            (value,) = list(p)
            kind = etree.QName(value).localname
            found[p.get("name")] = (kind, typed(kind, value.get("value")), value.get("unit"))
    return out


def start_value(v):
    return typed(v.type, v.start) if v.type != "Real" else float(v.start)


# -- structure ---------------------------------------------------------------------------------------

def test_archive_holds_the_ssd_and_the_packed_fmus(ssp_path, plant_fmu, controller_fmu):
    with zipfile.ZipFile(ssp_path) as zf:
        names = zf.namelist()
        assert names == sorted(names) == ["SystemStructure.ssd", "resources/FlexibleJointPlant.fmu",
                                          "resources/SmcHgoController.fmu"]
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}, "timestamps not fixed"
        assert zf.read("resources/FlexibleJointPlant.fmu") == plant_fmu.read_bytes()
        assert zf.read("resources/SmcHgoController.fmu") == controller_fmu.read_bytes()


def test_ssd_validates_against_the_ssp_schemas(ssp_path, ssd_root):
    read_ssd(str(ssp_path), validate=True)  # fmpy's check with the SSP 1.0 SystemStructureDescription.xsd
    schema = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureParameterValues.xsd"))
    sets = ssd_root.findall(".//ssv:ParameterSet", NS)
    assert len(sets) == 2
    for s in sets:  # the inline sets, against the ParameterValues schema (lax inside the SSD)
        assert schema.validate(s), schema.error_log


def test_schema_check_can_fail(ssp_path, tmp_path):
    """Control: the same check rejects an SSD whose Connector has a kind the standard lacks."""
    broken = tmp_path / "broken.ssp"
    rewrite_ssd(ssp_path, broken, lambda text: text.replace('kind="output"', 'kind="outlet"', 1))
    with pytest.raises(Exception, match="Failed to validate"):
        read_ssd(str(broken), validate=True)


def test_components_connectors_and_output_feedback_connections(ssd_root, plant_md, controller_md):
    assert ssd_root.get("version") == "1.0"
    comps = ssd_root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert {c.get("name"): (c.get("type"), c.get("source")) for c in comps} == {
        name: ("application/x-fmu-sharedlibrary", f"resources/{ident}.fmu") for name, ident in COMPONENTS.items()}
    mds = {"plant": plant_md, "controller": controller_md}
    for c in comps:
        variables = {v.name: v for v in mds[c.get("name")].modelVariables}
        for conn in c.findall("ssd:Connectors/ssd:Connector", NS):
            v = variables[conn.get("name")]
            (ty,) = list(conn)
            assert (conn.get("kind"), etree.QName(ty).localname, ty.get("unit")) == (v.causality, v.type, v.unit)
    connections = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                   for c in ssd_root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)}
    assert connections == {("plant", "theta1", "controller", "y"), ("controller", "u", "plant", "tau")}
    connectors = {(c.get("name"), conn.get("name"), conn.get("kind"))
                  for c in comps for conn in c.findall("ssd:Connectors/ssd:Connector", NS)}
    assert connectors == {("plant", "theta1", "output"), ("plant", "tau", "input"),
                          ("controller", "y", "input"), ("controller", "u", "output")}


def test_default_experiment_and_step(ssd_root):
    exp = ssd_root.find("ssd:DefaultExperiment", NS)
    assert (float(exp.get("startTime")), float(exp.get("stopTime"))) == (0.0, 10.0)
    algo = exp.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(algo.get("baseStepSize")) == STEP  # the step the README gives for eps = 0.01


def test_every_unit_named_is_defined_in_the_ssd(ssd_root, plant_md, controller_md):
    """The XML schema cannot see a dangling unit reference: every unit attribute, on connectors and on
    parameters, names an ssc:Unit of the SSD's Units, with the base units of the model descriptions."""
    defined = {u.get("name"): u for u in ssd_root.iterfind("ssd:Units/ssc:Unit", NS)}
    named = {e.get("unit") for e in ssd_root.iter() if e.get("unit") is not None and e.tag != f"{{{NS['ssc']}}}Unit"}
    assert named and named <= set(defined), sorted(named - set(defined))
    md_units = {u.name: u for md in (plant_md, controller_md) for u in md.unitDefinitions}
    for name in named:
        base = defined[name].find("ssc:BaseUnit", NS)
        expected = md_units[name].baseUnit
        for attr in ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset"):
            want = getattr(expected, attr, None) if expected is not None else None
            got = base.get(attr) if base is not None else None
            if want not in (None, 0, 0.0) or got is not None:
                default = 1.0 if attr == "factor" else 0.0
                assert float(got if got is not None else default) == float(want if want is not None else default), (name, attr)


def test_every_parameter_is_bound_at_its_start_value(ssd_root, plant_md, controller_md):
    found = bindings(ssd_root)
    for name, md in (("plant", plant_md), ("controller", controller_md)):
        params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
        assert sorted(found[name]) == sorted(params), name
        for pname, (kind, value, unit) in found[name].items():
            v = params[pname]
            assert (kind, value, unit) == (v.type, start_value(v), v.unit), f"{name}.{pname}"


def test_bindings_are_the_papers_default_case(ssd_root):
    found = bindings(ssd_root)
    for comp, values in SCENARIO.items():
        assert {n: found[comp][n][1] for n in values} == values, comp


# -- runs --------------------------------------------------------------------------------------------

def rewrite_ssd(src, dst, edit):
    """Copy an SSP with its SystemStructure.ssd text passed through edit."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "SystemStructure.ssd":
                data = edit(data.decode()).encode()
            zout.writestr(info, data)


def with_bindings(src, dst, values):
    """Copy an SSP, changing the bound values {component: {name: value}} in its SSD."""
    def edit(text):
        root = etree.fromstring(text.encode())
        for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
            for p in comp.findall(".//ssv:Parameter", NS):
                if p.get("name") in values.get(comp.get("name"), {}):
                    value = values[comp.get("name")][p.get("name")]
                    list(p)[0].set("value", str(value).lower() if isinstance(value, bool) else repr(value))
        return etree.tostring(root, xml_declaration=True, encoding="UTF-8").decode()
    rewrite_ssd(src, dst, edit)
    return dst


def fmpy_parameter_set(ssp):
    """The SSD's component bindings, read with fmpy's parser, as the one parameter_set simulate_ssp
    applies: names prefixed "<component>.", Boolean literals as bool (see the module docstring)."""
    ssd = read_ssd(str(ssp), validate=True)
    out = ParameterSet(name="bindings")
    for comp in ssd.system.elements:
        for binding in comp.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    p.name = f"{comp.name}.{p.name}"
                    if p.type == "Boolean":
                        p.value = typed("Boolean", p.value)
                    out.parameters.append(p)
    return out


def run_fmpy(ssp, step, stop):
    """simulate_ssp, realigned: row k = outputs at t_k = k h, k = 1..stop / h."""
    r = simulate_ssp(str(ssp), stop_time=stop, step_size=step, parameter_set=fmpy_parameter_set(ssp))
    n = int(round(stop / step))
    assert len(r) in (n, n + 1), len(r)
    return {"theta1": r["plant.theta1"][:n], "u": r["controller.u"][:n]}


def run_libcosim(ssp, steps, tmp):
    """libcosim_ssp_run.py in a child process; the SSD's own step."""
    cfg, out = tmp / "config.json", tmp / "samples.npy"
    cfg.write_text(json.dumps({"ssp": str(ssp), "steps": steps}))
    run = subprocess.run([sys.executable, str(HERE / "libcosim_ssp_run.py"), str(cfg), str(out)],
                         capture_output=True, text=True, timeout=600, env=dict(os.environ, TMPDIR=str(tmp)), cwd=tmp)
    lines = [line for line in run.stdout.splitlines() if line.startswith("RESULT ")]
    report = json.loads(lines[-1][len("RESULT "):]) if lines else None
    if run.returncode != 0 or not report or not report["ok"]:
        pytest.fail(f"libcosim child ended with {run.returncode}; report: {report}\n"
                    f"{(run.stdout + run.stderr)[-4000:]}", pytrace=False)
    return np.load(out), report


def master(step, stop, zero_start, values=None):
    values = values or {}
    return cosimulate(Case(step=step, stop_time=stop, inputs_start_at_zero=zero_start,
                           plant=values.get("plant", {}), ctrl=values.get("controller", {})))


def max_diffs(a, b):
    return {n: float(np.max(np.abs(np.asarray(a[n]) - np.asarray(b[n])))) for n in ("theta1", "u")}


def assert_agree(a, b, what):
    d = max_diffs(a, b)
    assert all(x <= TOL for x in d.values()), f"{what}: max |difference| {d} > {TOL:g}"


@pytest.fixture(scope="module")
def measured():
    """The measured differences, written to results/ssp_comparison.md after the module's tests."""
    rows = []
    yield rows
    if rows:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(
            f"# dist/{SSP} in SSP importers vs sfjrm_cosim.masters.cosim.cosimulate (output feedback, the SSD's "
            f"bindings, 0..{STOP:g} s)\n\nWritten by `.venv/bin/python -m pytest tests/masters/test_ssp.py`.\n\n"
            "| importer | h [s] | compared with | max abs d theta1 [rad] | max abs d u [N.m] |\n|---|---|---|---|---|\n"
            + "".join(f"| {a} | {h:g} | {b} | {d['theta1']:.2e} | {d['u']:.2e} |\n" for a, h, b, d in rows))


@pytest.fixture(scope="module")
def fmpy_run(ssp_path):
    return run_fmpy(ssp_path, STEP, STOP)


def test_fmpy_runs_the_ssp_as_a_jacobi_master_from_zero(fmpy_run, measured):
    """fmpy equals the project's master with the connected inputs at 0 over the first step."""
    ref = master(STEP, STOP, zero_start=True)
    ref = {n: ref[n][1:] for n in ("theta1", "u")}
    measured.append(("fmpy.ssp.simulate_ssp", STEP, "master, inputs_start_at_zero", max_diffs(fmpy_run, ref)))
    assert_agree(fmpy_run, ref, "fmpy.ssp vs the zero-start master")


def test_fmpy_differs_from_gauss_seidel_by_a_first_order_start_error(ssp_path, fmpy_run, measured):
    """The only difference to the Gauss-Seidel master is y = 0 instead of theta1(0) = 0.1 rad over the
    first step [0, h] (u(0) = 0 in both: the observer starts at 0, where F = 0 and s = 0). That is a
    y pulse of area 0.1 h, so theta1 differs by O(h): halving h halves the difference."""
    diffs = {}
    for h in (STEP, STEP / 2, STEP / 4):
        run = fmpy_run if h == STEP else run_fmpy(ssp_path, h, STOP)
        ref = master(h, STOP, zero_start=False)
        ref = {n: ref[n][1:] for n in ("time", "theta1", "u")}
        d = max_diffs(run, ref)
        measured.append(("fmpy.ssp.simulate_ssp", h, "master (Gauss-Seidel)", d))
        if h == STEP:
            for after in (0.01, 0.1, 0.5):
                late = ref["time"] > after
                measured.append(("fmpy.ssp.simulate_ssp", h, f"master (Gauss-Seidel), t > {after:g} s",
                                 max_diffs({n: run[n][late] for n in ("theta1", "u")},
                                           {n: ref[n][late] for n in ("theta1", "u")})))
        diffs[h] = d["theta1"]
    d = list(diffs.values())
    assert d[0] > 1e3 * TOL, f"the zero start makes no difference: {diffs}"
    assert d[1] / d[0] < 0.6 and d[2] / d[1] < 0.6, f"not first order in h: {diffs}"
    assert max(v / h for h, v in diffs.items()) < 35.0, f"max |dtheta1| / h: {diffs}"


def test_libcosim_runs_the_ssp_like_the_gauss_seidel_master(ssp_path, tmp_path, measured):
    steps = int(round(STOP / STEP))
    lc, report = run_libcosim(ssp_path, steps, tmp_path)
    assert report["final_time_ns"] == steps * 100_000, "the SSD's step 1e-4 s was not used"
    assert lc["theta1"][0] == 0.1
    ref = master(STEP, STOP, zero_start=False)
    measured.append(("libcosim (from_ssp_file)", STEP, "master (Gauss-Seidel)", max_diffs(lc, ref)))
    assert_agree(lc, ref, "libcosim SSP vs the master")


@pytest.mark.parametrize("tool", ["fmpy", "libcosim"])
def test_each_binding_form_reaches_the_fmus(tool, ssp_path, tmp_path):
    """Real, Boolean and Integer bindings changed in a copy of the SSD change the run as the same
    start values change the master's run (and the changed run is far from the default one)."""
    other = with_bindings(ssp_path, tmp_path / "other.ssp", OTHER)
    assert {c: {n: bindings_of(other)[c][n][1] for n in v} for c, v in OTHER.items()} == OTHER
    stop = 0.2
    if tool == "fmpy":
        run = run_fmpy(other, STEP, stop)
        ref = master(STEP, stop, zero_start=True, values=OTHER)
        ref = {n: ref[n][1:] for n in ("theta1", "u")}
        default = master(STEP, stop, zero_start=True)
        default = {n: default[n][1:] for n in ("theta1", "u")}
    else:
        run, _ = run_libcosim(other, int(round(stop / STEP)), tmp_path)
        ref = master(STEP, stop, zero_start=False, values=OTHER)
        default = master(STEP, stop, zero_start=False)
    assert_agree(run, ref, f"{tool} on the changed SSD vs the master with the same values")
    assert max_diffs(run, default)["theta1"] > 1e-3, "the changed bindings had no effect"


def bindings_of(ssp):
    with zipfile.ZipFile(ssp) as zf:
        return bindings(etree.parse(io.BytesIO(zf.read("SystemStructure.ssd"))).getroot())


def test_fmpy_ignores_the_ssds_bindings(ssp_path, tmp_path):
    """Evidence for the limitation worked around above: without a parameter_set, simulate_ssp runs
    the FMUs' start values whatever the SSD binds."""
    other = with_bindings(ssp_path, tmp_path / "other.ssp", OTHER)
    stop = 0.2
    r = simulate_ssp(str(other), stop_time=stop, step_size=STEP)
    n = int(round(stop / STEP))
    run = {"theta1": r["plant.theta1"][:n], "u": r["controller.u"][:n]}
    default = master(STEP, stop, zero_start=True)
    assert_agree(run, {k: default[k][1:] for k in ("theta1", "u")}, "fmpy.ssp without parameter_set vs defaults")


def test_fmpy_sets_the_boolean_literal_false_as_true(ssp_path, tmp_path):
    """Evidence for the Boolean conversion above: in an SSD binding saturate = false, passed as the
    SSD's literal string, the binding reaches the controller as true (the clamp stays on); converted
    to bool, it switches the clamp off."""
    unclamped = with_bindings(ssp_path, tmp_path / "unclamped.ssp", {"controller": {"saturate": False}})
    stop = 0.2
    n = int(round(stop / STEP))
    literal = fmpy_parameter_set(unclamped)
    for p in literal.parameters:
        if p.type == "Boolean":
            p.value = "true" if p.value else "false"
    assert any(p.name == "controller.saturate" and p.value == "false" for p in literal.parameters)
    r = simulate_ssp(str(unclamped), stop_time=stop, step_size=STEP, parameter_set=literal)
    clamped = master(STEP, stop, zero_start=True)
    assert_agree({"theta1": r["plant.theta1"][:n], "u": r["controller.u"][:n]},
                 {k: clamped[k][1:] for k in ("theta1", "u")}, "fmpy.ssp with the literal 'false'")
    converted = run_fmpy(unclamped, STEP, stop)
    assert np.abs(converted["u"]).max() > 20.0, "saturate = false did not switch the clamp off"


# -- the loop through the encoder: dist/SfjrmClosedLoopEncoder.ssp -----------------------------------

ENCODER_SSP = "SfjrmClosedLoopEncoder.ssp"
ENCODER_COMPONENTS = {**COMPONENTS, "sensor": "EncoderSensor"}

encoder_ssp, encoder_root = ssp_fixtures(ENCODER_SSP, "encoder_ssp", "encoder_root")


def test_encoder_archive_holds_the_ssd_and_the_three_fmus(encoder_ssp, plant_fmu, controller_fmu, sensor_fmu):
    with zipfile.ZipFile(encoder_ssp) as zf:
        names = zf.namelist()
        assert names == sorted(names) == ["SystemStructure.ssd", "resources/EncoderSensor.fmu",
                                          "resources/FlexibleJointPlant.fmu", "resources/SmcHgoController.fmu"]
        for fmu in (plant_fmu, controller_fmu, sensor_fmu):
            assert zf.read(f"resources/{fmu.name}") == fmu.read_bytes(), fmu.name


def test_encoder_ssd_validates_and_connects_through_the_sensor(encoder_ssp, encoder_root, plant_md,
                                                                controller_md, sensor_md):
    read_ssd(str(encoder_ssp), validate=True)
    schema = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureParameterValues.xsd"))
    sets = encoder_root.findall(".//ssv:ParameterSet", NS)
    assert len(sets) == 3 and all(schema.validate(s) for s in sets), schema.error_log
    comps = encoder_root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert {c.get("name"): c.get("source") for c in comps} == {
        name: f"resources/{ident}.fmu" for name, ident in ENCODER_COMPONENTS.items()}
    connections = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                   for c in encoder_root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)}
    assert connections == {("plant", "theta1", "sensor", "theta"), ("sensor", "theta_measured", "controller", "y"),
                           ("controller", "u", "plant", "tau")}
    found = bindings(encoder_root)
    mds = {"plant": plant_md, "controller": controller_md, "sensor": sensor_md}
    for name, md in mds.items():
        variables = {v.name: v for v in md.modelVariables}
        params = {n: v for n, v in variables.items() if v.causality == "parameter"}
        assert sorted(found[name]) == sorted(params), name
        for pname, (kind, value, unit) in found[name].items():
            v = params[pname]
            assert (kind, value, unit) == (v.type, start_value(v), v.unit), f"{name}.{pname}"
        comp = next(c for c in comps if c.get("name") == name)
        for conn in comp.findall("ssd:Connectors/ssd:Connector", NS):
            v = variables[conn.get("name")]
            (ty,) = list(conn)
            assert (conn.get("kind"), etree.QName(ty).localname, ty.get("unit")) == (v.causality, v.type, v.unit)


def test_fmpy_runs_the_encoder_loop_with_a_held_measurement(encoder_ssp):
    """fmpy.ssp's Jacobi loop over the three FMUs at h = 1e-4 with the bindings (sample_period = 1e-3):
    the controller's y is the sensor's output, which changes only at a multiple k T of 1e-3 and one step
    later, and is then one of the link angles the plant produced (the encoder passes theta1 through
    exactly). The second change is the Jacobi order meeting the sensor's direct feedthrough: fmpy
    reads the outputs at k T after the step, when the sensor's theta is still the one of k T - h, and
    sets the connected theta of k T only before the next step, which takes sample k again."""
    stop, h = 0.2, STEP
    r = simulate_ssp(str(encoder_ssp), stop_time=stop, step_size=h, parameter_set=fmpy_parameter_set(encoder_ssp))
    t, y, theta1 = r["time"], r["sensor.theta_measured"], r["plant.theta1"]
    changes = np.flatnonzero(np.diff(y) != 0) + 1
    assert len(changes) > 100, len(changes)
    # Row j holds the outputs after step j (time t_j + h, see the module docstring).
    after = (t[changes] + h) / 1e-3  # in sample periods
    offset = after - np.floor(after + 1e-6)
    assert np.all((offset < 1e-6) | (np.abs(offset - 0.1) < 1e-6)), "y changed between samples"
    assert set(y[changes]) <= set(theta1), "a sample is not a theta1 the plant produced"
    assert np.isfinite(r["controller.u"]).all() and np.abs(theta1).max() < 1.0
