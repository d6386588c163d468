"""`python -m sfjrm_cosim campaign`: draw the sets, run them on Dask, write the report (or, with
--check-convergence K, compare the steps on the first K sets; with --sweep NAME=V1,V2,..., run them at
every value of a controller parameter into OUT/sweep/)."""

from pathlib import Path

from sfjrm_cosim.jobs.campaign import convergence, driver, metrics, report, sampling, sweep, sweep_report, theory
from sfjrm_cosim.provenance import Origin


def run(n: int, seed: int, workers: int, scheduler, out: Path, stop_time: float, dist: Path,
        names=None, check_convergence: int = 0, show_progress: bool = True, connect_timeout: float = 10.0,
        origin: Origin | None = None, sweep_text: str | None = None, master: str = "native"):
    """The campaign (or its sweep or convergence check) on ``master``; an interrupted campaign or sweep
    resumes from its journal (OUT/.journal/) when started again with the same arguments."""
    origin = Origin.of(origin, "campaign" + (f" --sweep {sweep_text}" if sweep_text else ""))
    swept = sweep.parse(sweep_text) if sweep_text else None
    for fmu in ("FlexibleJointPlant.fmu", "SmcHgoController.fmu"):
        if not (dist / fmu).is_file():
            raise SystemExit(f"campaign: {dist / fmu} not found (run `cargo xtask dist` first)")
    if stop_time <= metrics.WINDOW:
        raise SystemExit(f"campaign: --stop-time must exceed the criterion's window of {metrics.WINDOW:g} s")
    sets = sampling.draw(n, seed)
    if swept:
        return run_sweep(sets, swept, n, seed, workers, scheduler, out / "sweep", stop_time, dist, names,
                         show_progress, connect_timeout, origin, master)
    if check_convergence:
        try:
            convergence.run(out, sets[:check_convergence], dist, stop_time, workers, scheduler, names,
                            origin=origin, master=master)
        except ConnectionError as e:
            raise SystemExit(f"campaign: {e}") from None
        print(f"wrote {out / 'convergence.md'}")
        return None
    configs = driver.configurations(dist, stop_time, names)
    try:
        rows, info = driver.run(sets, configs, stop_time, dist, workers, scheduler, show_progress, connect_timeout,
                                master=master, journal_dir=out / ".journal")
    except ConnectionError as e:
        raise SystemExit(f"campaign: {e}") from None
    summary = report.write(out, sets, rows, configs, info, n, seed, stop_time, written_by=origin.line())
    driver.forget(out / ".journal")
    for name, c in summary["controllers"].items():
        print(f"{name:13s} stabilized {c['stabilized']:5d} / {c['runs']} = {c['fraction']:.3f} "
              f"(95 % CI {c['ci95'][0]:.3f}..{c['ci95'][1]:.3f}); FMU errors {c['failed_runs']}")
    print(f"{info['runs']} runs on {info['workers']} worker(s): {info['wall_time_s']:.1f} s; wrote {out}/")
    return summary


def run_sweep(sets, swept, n, seed, workers, scheduler, out: Path, stop_time, dist: Path, names, show_progress,
              connect_timeout, origin: Origin, master: str = "native"):
    name, values = swept
    configs = sweep.configurations(driver.configurations(dist, stop_time, names or sweep.CONTROLLERS), name, values)
    try:
        rows, info = driver.run(sweep.with_nominal(sets), configs, stop_time, dist, workers, scheduler,
                                show_progress, connect_timeout, master=master, journal_dir=out / ".journal")
    except ConnectionError as e:
        raise SystemExit(f"campaign: {e}") from None
    drawn, nominal = sweep.records(sets, rows, configs, name)
    t, xi = theory.nominal_trajectory(dist, stop_time)
    s = {"n": n, "seed": seed, "stop_time": stop_time, "reaching_gain": theory.REACHING_GAIN,
         **sweep.summarize(drawn, nominal, configs, name, values), "theory": theory.bound(t, xi), **info}
    s = sweep_report.write(out, drawn, {"written_by": origin.line(), **s})
    driver.forget(out / ".journal")
    for controller, c in s["controllers"].items():
        for e in c["values"]:
            print(f"{controller:13s} {name} = {e['value']:<6g} stabilized {e['stabilized']:4d} / {e['runs']} "
                  f"(95 % CI {e['ci95'][0]:.3f}..{e['ci95'][1]:.3f}); median peak |u| {e['median_peak_u']:.3g} N.m, "
                  f"time at the clamp {100 * e['mean_clamp_fraction']:.2g} %, chattering {e['median_hp_rms']:.3g} N.m")
        print(f"{controller:13s} smallest: {sweep_report.smallest_text(s, controller)}")
    print(f"theory: sup |Y| = {s['theory']['sup']:.3g}; {info['runs']} runs on {info['workers']} worker(s): "
          f"{info['wall_time_s']:.1f} s; wrote {out}/")
    return s
