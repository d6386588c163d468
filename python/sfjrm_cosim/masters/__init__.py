"""The masters of the closed loop and what they share: ``case`` (what one closed-loop run is, `Case`,
and the columns of its result), ``cosim`` (the fmpy co-simulation master, the reference),
``native`` (the Rust master behind the same `Case`), ``model_exchange`` (both FMUs as Model Exchange
FMUs, one ODE solved by scipy) and ``reference`` (the loop written from the paper, solved by scipy:
the independent continuous-time reference). The jobs (`sfjrm_cosim.jobs`) run them; nothing here
imports a job."""
