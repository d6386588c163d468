"""EncoderSensor through its packed binary (fmpy's FMU2Slave, co-simulation; fmpy.simulate_fmu, model
exchange), against computations written from the interface spec: the floor of theta / q in exact
rational arithmetic, an independent ChaCha20 (numpy, checked against RFC 7539's block-function test
vector) with Box-Muller in numpy's glibc libm, and statistics of the noise (scipy.stats)."""

import math
from ctypes import c_double
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Model
from scipy import stats

from refusals import expect_refused
from sensor_io import quantized, quantum

RESULTS = Path(__file__).resolve().parents[2] / "results" / "encoder_sensor.md"


# -- an independent ChaCha20 (RFC 7539 section 2.3, djb's 64-bit counter / 64-bit nonce layout) ------

CONSTANTS = np.array([0x61707865, 0x3320646E, 0x79622D32, 0x6B206574], dtype=np.uint32)


def _rotl(x, n):
    return (x << np.uint32(n)) | (x >> np.uint32(32 - n))


def chacha20_blocks(key_words, counters, nonce=(0, 0)):
    """The 16-word keystream blocks for an array of 64-bit block counters (state words 12-13 the counter,
    14-15 the nonce), vectorized over the counters."""
    counters = np.asarray(counters, dtype=np.uint64)
    n = counters.size
    state = np.empty((16, n), dtype=np.uint32)
    state[0:4] = CONSTANTS[:, None]
    state[4:12] = np.asarray(key_words, dtype=np.uint32)[:, None]
    state[12] = (counters & np.uint64(0xFFFFFFFF)).astype(np.uint32)
    state[13] = (counters >> np.uint64(32)).astype(np.uint32)
    state[14], state[15] = nonce
    x = state.copy()

    def qr(a, b, c, d):
        x[a] += x[b]; x[d] ^= x[a]; x[d] = _rotl(x[d], 16)  # noqa: E702
        x[c] += x[d]; x[b] ^= x[c]; x[b] = _rotl(x[b], 12)  # noqa: E702
        x[a] += x[b]; x[d] ^= x[a]; x[d] = _rotl(x[d], 8)  # noqa: E702
        x[c] += x[d]; x[b] ^= x[c]; x[b] = _rotl(x[b], 7)  # noqa: E702

    for _ in range(10):
        qr(0, 4, 8, 12), qr(1, 5, 9, 13), qr(2, 6, 10, 14), qr(3, 7, 11, 15)
        qr(0, 5, 10, 15), qr(1, 6, 11, 12), qr(2, 7, 8, 13), qr(3, 4, 9, 14)
    return (x + state).T  # (n, 16)


def test_the_reference_chacha20_gives_rfc_7539s_block():
    """RFC 7539 section 2.3.2: key 00..1f, block count 1, nonce 00:00:00:09:00:00:00:4a:00:00:00:00
    (IETF layout: word 12 the counter, 13-15 the nonce, which is the 64/64 layout with counter
    0x0900000001 and nonce words (0x4a000000, 0))."""
    key = np.frombuffer(bytes(range(32)), dtype="<u4")
    block = chacha20_blocks(key, [(0x09000000 << 32) | 1], nonce=(0x4A000000, 0))[0]
    assert [int(w) for w in block[:4]] == [0xE4E7F110, 0x15593BD1, 0x1FDD0F50, 0xC47120A3]
    assert [int(w) for w in block[12:]] == [0xD19C12B5, 0xB94E16DE, 0xE883D0CB, 0x4E3C50A2]


def reference_gaussians(seed, indices):
    """Box-Muller deviates of samples k (docs/sensor.md): key = seed (LE) + 28 zero bytes, stream 0;
    sample k takes 64-bit words 2k, 2k+1 of the keystream (block k // 4, words 4 (k % 4) ...)."""
    indices = np.asarray(indices, dtype=np.int64)
    key = np.zeros(8, dtype=np.uint32)
    key[0] = seed
    blocks = chacha20_blocks(key, (indices // 4).astype(np.uint64))
    col = (indices % 4) * 4
    rows = np.arange(indices.size)
    words = [blocks[rows, col + j].astype(np.uint64) for j in range(4)]
    w1 = words[0] | (words[1] << np.uint64(32))
    w2 = words[2] | (words[3] << np.uint64(32))
    u1 = ((w1 >> np.uint64(11)).astype(np.float64) + 0.5) * 2.0 ** -53
    u2 = ((w2 >> np.uint64(11)).astype(np.float64) + 0.5) * 2.0 ** -53
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


# -- co-simulation runs ------------------------------------------------------------------------------

def signal(t):
    """A test input defined as a function of time."""
    return 0.8 * math.sin(2.3 * t) + 0.3 * math.cos(7.1 * t) - 0.05


def run(make_sensor, h, stop, theta=signal, **params):
    """The master's loop: at t_i = i h set theta(t_i), read theta_measured, step. [(t_i, y_i)]."""
    s = make_sensor()
    s.initialize(theta=theta(0.0), **params)
    n = int(round(stop / h))
    out = []
    for i in range(n + 1):
        t = i * h
        out.append((t, s.read(theta(t))))
        if i < n:
            s.step(t, h)
    return s, out


def expected_sample(t_points, i, period, theta):
    """What the spec says the output at t_points[i] is: sample k = floor(t / T) (t within 1e-9 of k T is
    on it), taken at k T from theta as the master set it at the last communication point <= k T."""
    t = t_points[i]
    k = math.floor(t / period + 1e-9)
    tk = k * period
    j = max(m for m in range(i + 1) if t_points[m] <= tk + 1e-9 * max(1.0, tk))
    return theta(t_points[j])


@pytest.mark.parametrize("h", [2.5e-4, 3e-4, 1e-3, 2.5e-3, 7e-3])
def test_sample_and_hold_timing_is_exact(make_sensor, h):
    """T = 1e-3: steps that divide it, that do not, that are longer than it: each output is the sample
    the spec names, bit for bit (no quantization, no noise: theta itself)."""
    period = 1e-3
    _, out = run(make_sensor, h, 0.1, sample_period=period)
    times = [t for t, _ in out]
    for i, (t, y) in enumerate(out):
        assert y == expected_sample(times, i, period, signal), f"t = {t}"
    held = sum(1 for a, b in zip(out, out[1:]) if a[1] == b[1])
    if h < period:
        assert held > 0, "a sample is held over several communication points"


def test_the_same_samples_at_h_1e_4_and_1e_3(make_sensor):
    params = dict(sample_period=1e-3, counts_per_rev=2048, noise_std=2e-3, noise_seed=5)
    _, fine = run(make_sensor, 1e-4, 1.0, **params)
    _, coarse = run(make_sensor, 1e-3, 1.0, **params)
    assert [y for _, y in fine[::10]] == [y for _, y in coarse]
    # Held in between: the ten points of each period read the same sample.
    for k in range(len(coarse) - 1):
        assert {fine[10 * k + j][1] for j in range(10)} == {coarse[k][1]}


def test_quantization_is_an_exact_floor(make_sensor):
    """sample_period = 0 (a reading at every communication point): random angles over +-20 rad, the cell
    edges n q and the doubles just below them, against the exact floor."""
    counts = 1000
    q = quantum(counts)
    rng = np.random.default_rng(3)
    angles = list(rng.uniform(-20.0, 20.0, 3000))
    for n in range(-50, 51):
        edge = n * q
        angles += [edge, math.nextafter(edge, -math.inf), math.nextafter(edge, math.inf)]
    angles += [0.0, -0.0, -1e-300, 1e-300]
    s = make_sensor()
    s.initialize(sample_period=0.0, counts_per_rev=counts)
    t = 0.0
    for theta in angles:
        y = s.read(theta)
        assert y == quantized(theta, counts), theta
        m = round(y / q)
        assert y == m * q and y <= theta < (m + 1) * q, theta  # an exact multiple, below theta
        s.step(t, 1e-3)
        t += 1e-3
    # Floor, not truncation: just below 0 reads -q, and an edge reads itself.
    assert quantized(-1e-300, counts) == -q and quantized(-3 * q, counts) == -3 * q


def test_noise_is_the_keyed_chacha20_box_muller_deviate(make_sensor):
    """2000 samples of seed 11 against the independent ChaCha20 and Box-Muller (numpy's libm, so within
    a few ulps, not bit for bit)."""
    sigma = 0.01
    _, out = run(make_sensor, 1e-3, 2.0, theta=lambda t: 0.0, noise_std=sigma, noise_seed=11)
    got = np.array([y for _, y in out]) / sigma
    want = reference_gaussians(11, np.arange(len(out)))
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-14)


def test_noise_is_white_gaussian(make_sensor):
    """1e5 samples (theta = 0, sigma = 1e-2, seed 1): mean within 4 sigma / sqrt(n); the sample variance
    within the chi-square(n - 1) interval of probability 1 - 1e-6; the lag 1..20 autocorrelations
    within 4 / sqrt(n); D'Agostino-Pearson's normality test at p > 1e-3; and, bit for bit or to ulps,
    the independent generator's deviates."""
    n, sigma = 100_000, 1e-2
    s = make_sensor()
    s.initialize(noise_std=sigma, noise_seed=1, sample_period=1e-3)
    ys = np.empty(n)
    for i in range(n):
        ys[i] = s.read(0.0)
        s.step(i * 1e-3, 1e-3)
    z = ys / sigma
    mean = z.mean()
    var = z.var(ddof=1)
    lo, hi = stats.chi2.ppf([0.5e-6, 1 - 0.5e-6], n - 1) / (n - 1)
    c = z - mean
    acf = np.array([np.dot(c[:-lag], c[lag:]) / np.dot(c, c) for lag in range(1, 21)])
    normality = stats.normaltest(z)
    line = (f"noise, n = {n}: mean {mean:+.5f} sigma (bound {4 / math.sqrt(n):.5f}), variance {var:.5f} "
            f"sigma^2 (interval [{lo:.5f}, {hi:.5f}]), max |acf(1..20)| {np.abs(acf).max():.5f} "
            f"(bound {4 / math.sqrt(n):.5f}), normaltest p = {normality.pvalue:.3f}")
    print(line)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("# EncoderSensor: the noise of 1e5 samples through the binary\n\n"
                       "Written by `.venv/bin/python -m pytest tests/fmus/test_encoder_sensor.py -k white`.\n\n"
                       f"| n | mean / sigma | bound | variance / sigma^2 | chi-square interval (1 - 1e-6) "
                       f"| max abs acf, lags 1..20 | bound | normaltest p |\n|---|---|---|---|---|---|---|---|\n"
                       f"| {n} | {mean:+.5f} | {4 / math.sqrt(n):.5f} | {var:.5f} | [{lo:.5f}, {hi:.5f}] "
                       f"| {np.abs(acf).max():.5f} | {4 / math.sqrt(n):.5f} | {normality.pvalue:.3f} |\n")
    assert abs(mean) < 4 / math.sqrt(n), line
    assert lo < var < hi, line
    assert np.all(np.abs(acf) < 4 / math.sqrt(n)), line
    assert normality.pvalue > 1e-3, line
    np.testing.assert_allclose(z, reference_gaussians(1, np.arange(n)), rtol=1e-13, atol=1e-14)


def test_different_seeds_give_different_sequences(make_sensor):
    runs = {seed: np.array([y for _, y in run(make_sensor, 1e-3, 2.0, theta=lambda t: 0.0,
                                                noise_std=1.0, noise_seed=seed)[1]])
            for seed in (0, 1, 2, 123456)}
    seeds = list(runs)
    for i, a in enumerate(seeds):
        for b in seeds[i + 1:]:
            assert np.all(runs[a] != runs[b]), (a, b)
            r = np.corrcoef(runs[a], runs[b])[0, 1]
            assert abs(r) < 4 / math.sqrt(runs[a].size), (a, b, r)
    _, again = run(make_sensor, 1e-3, 2.0, theta=lambda t: 0.0, noise_std=1.0, noise_seed=2)
    assert np.array_equal(runs[2], [y for _, y in again]), "the same seed gives the same sequence"


def test_rollback_and_serialized_states_redo_the_same_samples(make_sensor):
    params = dict(sample_period=1e-3, counts_per_rev=4096, noise_std=1e-3, noise_seed=3)
    s, _ = run(make_sensor, 3e-4, 0.0507, **params)
    t0 = round(0.0507 / 3e-4) * 3e-4
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)

    def go(x, h):
        out, t = [], t0
        for _ in range(40):
            out.append(x.read(signal(t)))
            x.step(t, h)
            t += h
        return out

    first = go(s, 3e-4)
    s.fmu.setFMUstate(state)
    assert go(s, 3e-4) == first, "after fmi2SetFMUstate"
    other = make_sensor()
    other.initialize(**params)
    other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
    assert go(other, 3e-4) == first, "in another instance, from the serialized bytes"
    s.fmu.freeFMUstate(state)


def test_noise_without_a_sample_period_is_refused_at_initialization(make_sensor):
    s = make_sensor()
    s.setup(sample_period=0.0, noise_std=1e-3)
    named = expect_refused(s, s.fmu.exitInitializationMode, "fmi2ExitInitializationMode", "noise_std")
    assert any("noise_std = 0.001 needs sample_period > 0" in r.message for r in named), named
    # The instance is intact: still in initialization mode, the parameter can be corrected.
    s.set(noise_std=0.0)
    s.fmu.exitInitializationMode()
    assert s.read(0.25) == 0.25


@pytest.mark.parametrize("name, value", [("noise_std", -1e-3), ("sample_period", -1e-3),
                                         ("counts_per_rev", -1), ("noise_seed", -1)])
def test_negative_parameters_are_refused(make_sensor, name, value):
    s = make_sensor()
    function = "fmi2SetInteger" if isinstance(value, int) else "fmi2SetReal"
    named = expect_refused(s, lambda: s.set(**{name: value}), function, name)
    assert any("outside [0, inf]" in r.message for r in named), named
    s.initialize()  # the start values stand
    assert s.read(0.5) == 0.5


# -- model exchange ---------------------------------------------------------------------------------

def input_table(stop, dt):
    t = np.arange(0.0, stop + dt / 2, dt)
    return np.array(list(zip(t, [signal(x) for x in t])), dtype=[("time", np.float64), ("theta", np.float64)])


def test_model_exchange_in_fmpy_reproduces_the_co_simulation_samples(make_sensor, sensor_fmu):
    """fmpy.simulate_fmu as Model Exchange with the input signal given on the sample grid (linear in
    between): the samples are time events at k T and read theta then, so every output equals the
    co-simulated sample of floor(t / T)."""
    period, stop = 1e-2, 1.0
    params = dict(sample_period=period, counts_per_rev=512, noise_std=1e-3, noise_seed=4)
    _, cs = run(make_sensor, period, stop, **params)
    cs = np.array([y for _, y in cs])
    table = input_table(stop, period)
    r = simulate_fmu(str(sensor_fmu), fmi_type="ModelExchange", stop_time=stop, output_interval=2.5e-3,
                     input=table, start_values=params, output=["theta_measured"])
    checked = 0
    for t, y in zip(r["time"], r["theta_measured"]):
        k = math.floor(t / period + 1e-9)
        on_grid = abs(t - k * period) <= 1e-9
        if on_grid:
            continue  # fmpy records both sides of an event at its time
        assert y == cs[k], f"t = {t}: {y} vs {cs[k]}"
        checked += 1
    assert checked >= 200, checked


def me_instance(sensor_md, sensor_dir, **params):
    """A Model Exchange instance (fmpy's FMU2Model) initialized with params, after its first event
    iteration, in continuous-time mode."""
    fmu = FMU2Model(guid=sensor_md.guid, unzipDirectory=str(sensor_dir),
                    modelIdentifier=sensor_md.modelExchange.modelIdentifier, instanceName="sensor_me")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    vr = {v.name: v.valueReference for v in sensor_md.modelVariables}
    ints = {n: v for n, v in params.items() if n in ("counts_per_rev", "noise_seed")}
    reals = {n: v for n, v in params.items() if n not in ints}
    fmu.setInteger([vr[n] for n in ints], list(ints.values()))
    fmu.setReal([vr[n] for n in reals], list(reals.values()))
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu, vr


def test_model_exchange_counts_at_state_events(sensor_md, sensor_dir):
    """sample_period = 0 in Model Exchange, driven by a loop that does what the standard asks of a
    master (set time and input, read the indicators, enter event mode at a sign change): the output is
    the exact floor of theta at every point, and the count changes only at events."""
    counts = 64
    fmu, vr = me_instance(sensor_md, sensor_dir, sample_period=0.0, counts_per_rev=counts)
    z = (c_double * 2)()
    fmu.getEventIndicators(z, 2)
    # Inside the cell of count n: theta - n q >= 0 (0 on its lower edge, which belongs to it), (n+1) q - theta > 0.
    inside = lambda: z[0] >= 0 and z[1] > 0  # noqa: E731
    assert inside(), list(z)
    events, before = 0, fmu.getReal([vr["theta_measured"]])[0]
    for t in np.arange(1, 4001) * 5e-4:
        theta = 1.5 * math.sin(3.0 * t)
        fmu.setTime(t)
        fmu.setReal([vr["theta"]], [theta])
        fmu.getEventIndicators(z, 2)
        if not inside():
            assert fmu.getReal([vr["theta_measured"]])[0] == before, "the count moved before the event"
            fmu.enterEventMode()
            fmu.newDiscreteStates()
            fmu.enterContinuousTimeMode()
            events += 1
            fmu.getEventIndicators(z, 2)
            assert inside(), list(z)
        before = fmu.getReal([vr["theta_measured"]])[0]
        assert before == quantized(theta, counts), t
    readings = [quantized(1.5 * math.sin(3.0 * t), counts) for t in np.arange(0, 4001) * 5e-4]
    changes = sum(a != b for a, b in zip(readings, readings[1:]))
    assert events == changes > 50, (events, changes)  # one event per count change, no other
    fmu.terminate()
    fmu.freeInstance()


def test_fmpy_simulate_fmu_misses_input_driven_state_events(sensor_fmu):
    """A limitation of fmpy.simulate_fmu (0.3.32) that docs/sensor.md reports: its loop applies the
    input of a step after the solver's step, so the event indicators of an FMU without states, which
    move only with the input, do not change sign inside CVode's steps; most count changes are missed.
    With sample_period > 0 (time events) fmpy reproduces the samples exactly (test above)."""
    t = np.linspace(0.0, 2.0, 201)
    table = np.array(list(zip(t, 1.5 * np.sin(3.0 * t))), dtype=[("time", np.float64), ("theta", np.float64)])
    r = simulate_fmu(str(sensor_fmu), fmi_type="ModelExchange", stop_time=2.0, output_interval=1e-3,
                     input=table, start_values=dict(sample_period=0.0, counts_per_rev=64),
                     output=["theta_measured"])
    theta = np.interp(r["time"], t, 1.5 * np.sin(3.0 * t))
    exact = np.mean(r["theta_measured"] == np.array([quantized(x, 64) for x in theta]))
    print(f"fmpy CVode, sample_period = 0: {exact:.1%} of the outputs are the floor of theta")
    assert exact < 0.9


def test_model_exchange_refuses_a_continuous_pass_through(sensor_fmu):
    with pytest.raises(Exception):
        simulate_fmu(str(sensor_fmu), fmi_type="ModelExchange", stop_time=0.1,
                     start_values=dict(sample_period=0.0, counts_per_rev=0))


# The spec's table (section Sensor), by hand: name -> (type, causality, variability, start, unit).
SENSOR_SPEC = {
    "theta": ("Real", "input", "continuous", 0.0, "rad"),
    "theta_measured": ("Real", "output", "discrete", None, "rad"),
    "counts_per_rev": ("Integer", "parameter", "fixed", 0, None),
    "noise_std": ("Real", "parameter", "fixed", 0.0, "rad"),
    "noise_seed": ("Integer", "parameter", "fixed", 1, None),
    "sample_period": ("Real", "parameter", "fixed", 1e-3, "s"),
}


def test_the_sensor_declares_the_spec_table(sensor_md):
    declared = {v.name: v for v in sensor_md.modelVariables}
    for name, (kind, causality, variability, start, unit) in SENSOR_SPEC.items():
        v = declared[name]
        assert (v.type, v.causality, v.variability) == (kind, causality, variability), name
        if start is None:
            assert v.start is None, name
        else:
            assert float(v.start) == start, name
        assert v.unit == unit, name
    # Anything beyond the table is the sensor's own (the spec allows additions), never a renamed input,
    # output or parameter.
    extra = {n for n, v in declared.items() if n not in SENSOR_SPEC and v.causality in ("input", "output", "parameter")}
    assert extra == set(), extra
