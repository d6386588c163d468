"""`python -m sfjrm_cosim campaign`: draw the sets, run them on Dask, write the report (or, with
--check-convergence K, compare the steps on the first K sets)."""

from pathlib import Path

from sfjrm_cosim.campaign import convergence, driver, metrics, report, sampling
from sfjrm_cosim.provenance import Origin


def run(n: int, seed: int, workers: int, scheduler, out: Path, stop_time: float, dist: Path,
        names=None, check_convergence: int = 0, show_progress: bool = True, connect_timeout: float = 10.0,
        origin: Origin | None = None):
    origin = Origin.of(origin, "campaign")
    for fmu in ("FlexibleJointPlant.fmu", "SmcHgoController.fmu"):
        if not (dist / fmu).is_file():
            raise SystemExit(f"campaign: {dist / fmu} not found (run `cargo xtask dist` first)")
    if stop_time <= metrics.WINDOW:
        raise SystemExit(f"campaign: --stop-time must exceed the criterion's window of {metrics.WINDOW:g} s")
    sets = sampling.draw(n, seed)
    if check_convergence:
        try:
            convergence.run(out, sets[:check_convergence], dist, stop_time, workers, scheduler, names,
                            origin=origin)
        except ConnectionError as e:
            raise SystemExit(f"campaign: {e}") from None
        print(f"wrote {out / 'convergence.md'}")
        return None
    configs = driver.configurations(dist, stop_time, names)
    try:
        rows, info = driver.run(sets, configs, stop_time, dist, workers, scheduler, show_progress, connect_timeout)
    except ConnectionError as e:
        raise SystemExit(f"campaign: {e}") from None
    summary = report.write(out, sets, rows, configs, info, n, seed, stop_time, written_by=origin.line())
    for name, c in summary["controllers"].items():
        print(f"{name:13s} stabilized {c['stabilized']:5d} / {c['runs']} = {c['fraction']:.3f} "
              f"(95 % CI {c['ci95'][0]:.3f}..{c['ci95'][1]:.3f}); FMU errors {c['failed_runs']}")
    print(f"{info['runs']} runs on {info['workers']} worker(s): {info['wall_time_s']:.1f} s; wrote {out}/")
    return summary

