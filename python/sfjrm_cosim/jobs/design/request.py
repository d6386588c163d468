"""The hardware a `design` command line asks for (every check before any run)."""

from __future__ import annotations

import dataclasses

from sfjrm_cosim.jobs.design.hardware import CONTINUOUS, SENSORS, Hardware


def hardwares(args) -> list[Hardware]:
    """The hardware of ``--sensor`` (one of the seven, all, continuous) or of ``--counts-per-rev`` /
    ``--noise-std``, with ``--sample-period``, ``--u-max`` and ``--uncertainty`` applied; a ValueError
    says what is wrong."""
    custom = args.counts_per_rev is not None or args.noise_std is not None
    if args.sensor and custom:
        raise ValueError("give either --sensor or --counts-per-rev/--noise-std, not both")
    if not args.sensor and not custom:
        raise ValueError("say which hardware to design for: --sensor NAME (" + ", ".join(SENSORS)
                         + ", all, continuous) or your encoder's --counts-per-rev and/or --noise-std")
    if custom:
        if args.counts_per_rev is not None and args.counts_per_rev < 1:
            raise ValueError(f"--counts-per-rev must be >= 4 (leave it out for an encoder without quantization), "
                             f"got {args.counts_per_rev}")
        base = [Hardware(args.name, counts_per_rev=args.counts_per_rev or 0, noise_std=args.noise_std or 0.0)]
    else:
        base = []
        for name in args.sensor:
            if name == "all":
                base += list(SENSORS.values())
            elif name == "continuous":
                base.append(CONTINUOUS)
            elif name in SENSORS:
                base.append(SENSORS[name])
            else:
                raise ValueError(f"--sensor: unknown sensor {name!r}; known: {', '.join(SENSORS)}, all, continuous")
    changes = {k: v for k, v in (("sample_period", args.sample_period), ("u_max", args.u_max),
                                 ("uncertainty", args.uncertainty)) if v is not None}
    out = []
    for h in dict.fromkeys(base):
        if changes:
            if h.continuous and "sample_period" in changes:
                raise ValueError("--sample-period does not apply to the continuous measurement")
            moved = {k: v for k, v in changes.items() if getattr(h, k) != v}
            suffix = "".join(f"_{ {'sample_period': 'T', 'u_max': 'umax', 'uncertainty': 'U'}[k]}{v:g}"
                             for k, v in moved.items()).replace(" ", "")
            name = h.name + suffix if custom is False else h.name
            h = dataclasses.replace(h, name=name, **changes)
        out.append(h)
    return out
