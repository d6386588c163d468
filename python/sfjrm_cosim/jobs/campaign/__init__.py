"""The robustness campaign: N plant parameter sets drawn around the controller's nominal model, each
co-simulated through the FMUs in state feedback and in output feedback, on a Dask cluster.

Modules: ``sampling`` (the parameter sets), ``metrics`` (the stabilized criterion), ``runner`` (one
co-simulation on a worker), ``driver`` (the Dask client and the campaign), ``report`` (runs.csv,
summary.md/json, the plots), ``convergence`` (verdicts and metrics at h and h/10), ``effort`` (what a
run costs in control effort), ``sweep`` and ``sweep_report`` (the sets at every value of the
disturbance bound), ``theory`` (the bound the theory asks for), ``mismatch`` (why sets fail),
``job`` (the job) and ``cli`` (its command line).
"""
