"""The search: scipy's differential evolution over a space's coordinates, its population evaluated
on Dask through the ``workers`` hook (``Evaluator.map``), each setting once (a cache keyed on the
setting: DE proposes the same discrete point again). With the same seed, space, hardware and
sets a search proposes, evaluates and picks the same settings whatever the workers and their order:
DE's deferred updating waits for the whole population, gathered in order.

``grid`` evaluates every point of a (small or discrete) space: the exhaustive reference the tests
hold the optimizer to, and the paper's (eps, L) question.
"""

from __future__ import annotations

import itertools

import numpy as np
from distributed import as_completed
from scipy.optimize import differential_evolution
from tqdm import tqdm

from sfjrm_cosim.jobs.campaign.journal import Journal
from sfjrm_cosim.jobs.design import evaluate, objective, space
from sfjrm_cosim.jobs.design.hardware import Hardware


def evaluate_task(s, hw, sets, noise_base, plant_fmu, controller_fmu, sensor_fmu):
    """One setting on the search sets, in a worker: its summary (``objective.summarize``)."""
    e = evaluate.evaluate(s, hw, sets, noise_base,
                          {"plant_fmu": plant_fmu, "controller_fmu": controller_fmu, "sensor_fmu": sensor_fmu})
    return objective.summarize(e, hw.u_max, evaluate.STOP_TIME)


class Evaluator:
    """Settings evaluated on the search sets on a Dask client, each once; ``trials`` in the order
    they were first asked for."""

    def __init__(self, client, hw: Hardware, sets: list[dict], noise_base: int, blobs: dict, bar: tqdm | None = None,
                 journal: Journal | None = None):
        self.client, self.hw, self.sets, self.noise_base, self.bar = client, hw, sets, noise_base, bar
        self.fmus = {k: client.scatter(v, broadcast=True) for k, v in blobs.items()}
        self.sets_future = client.scatter(sets, broadcast=True)
        self.cache: dict[tuple, dict] = {}
        self.trials: list[dict] = []
        self.space = None
        self.fixed: dict = {}
        self.journal = journal
        self.resumed = 0
        """How many evaluations the journal of an interrupted run gave."""

    def evaluate(self, settings: list[dict]) -> list[dict]:
        """The summaries of ``settings``, the new ones run on the cluster in parallel (or read from the
        journal of an interrupted run of the same arguments)."""
        new = list({space.key(s): s for s in settings if space.key(s) not in self.cache}.values())
        done = {}
        if self.journal is not None:
            for s in new:
                task = Journal.task(space.key(s))
                if task in self.journal.done:
                    done[space.key(s)] = self.journal.done[task]
            self.resumed += len(done)
            if self.bar is not None and done:
                self.bar.update(len(done))
        futures = {self.client.submit(evaluate_task, s, self.hw, self.sets_future, self.noise_base, pure=False,
                                      **self.fmus): s for s in new if space.key(s) not in done}
        for future in as_completed(futures):
            m = future.result()
            done[space.key(futures[future])] = m
            if self.journal is not None:
                self.journal.record(space.key(futures[future]), m)
            if self.bar is not None:
                self.bar.update(1)
                best = min([*self.cache.values(), *done.values()], key=lambda t: t["score"])
                self.bar.set_postfix_str(f"best {best['stabilized']}/{best['sets']}"
                                         f"{'' if best['quiet'] else ' (not quiet)'}", refresh=False)
        for s in new:  # in the order asked, not the order finished
            self.cache[space.key(s)] = done[space.key(s)]
            self.trials.append(done[space.key(s)])
        return [self.cache[space.key(s)] for s in settings]

    # scipy's hooks: ``map`` evaluates a population in parallel, ``score`` reads one from the cache.
    def score(self, x) -> float:
        return self.cache[space.key(space.setting(self.space, self.fixed, x))]["score"]

    def map(self, func, population):
        self.evaluate([space.setting(self.space, self.fixed, x) for x in population])
        return [func(x) for x in population]

    def best(self) -> dict:
        """The best trial so far (ties: the first found)."""
        return min(self.trials, key=lambda t: t["score"])


def differential_evolution_search(ev: Evaluator, free, fixed: dict, seed: int, generations: int,
                                  population: int) -> dict:
    """DE (best1bin, Latin hypercube start, deferred updating, no polish) for ``generations`` after
    the first population of ``population`` x dimensions; the best setting found."""
    ev.space, ev.fixed = free, fixed
    result = differential_evolution(
        ev.score, [p.bounds() for p in free], maxiter=generations, popsize=population, tol=0.0, atol=0.0,
        mutation=(0.5, 1.0), recombination=0.7, rng=np.random.default_rng(seed), polish=False,
        init="latinhypercube", updating="deferred", workers=ev.map, integrality=[p.discrete for p in free])
    return {"nit": int(result.nit), "nfev": int(result.nfev), "message": str(result.message),
            "best": ev.cache[space.key(space.setting(free, fixed, result.x))]}


def budget(free, generations: int, population: int) -> int:
    """The most evaluations DE makes: (generations + 1) populations of population x dimensions."""
    return (generations + 1) * population * len(free)


def grid_points(free, fixed: dict, per_range: int) -> list[dict]:
    """Every combination of the space's values (``per_range`` log-spaced values for a range)."""
    axes = [p.grid(per_range) for p in free]
    out = []
    for values in itertools.product(*axes):
        out.append({**space.PAPER, **fixed, **{p.name: v for p, v in zip(free, values)}})
    return out


def sensitivity(ev: Evaluator, free, best: dict, per_range: int = 7) -> dict:
    """For each searched name: the best setting with that one name moved over its values."""
    out = {}
    for p in free:
        values = sorted(set(p.grid(per_range)) | ({best[p.name]} if best[p.name] is not None else set()))
        out[p.name] = ev.evaluate([{**best, p.name: v} for v in values])
    return out
