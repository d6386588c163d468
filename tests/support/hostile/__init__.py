"""The hostile suite (tests/fmus/test_hostile.py): an FMU's shared library called directly through
ctypes with hostile arguments, FMI 2.0 and FMI 3.0, co-simulation and model exchange.

- common.py: statuses, state names, the model description, Ctx (the log, "changes nothing", the
  count of checked calls, instances driven into a state) over neutral calls;
- fmi2.py, fmi3.py: one wrapper per standard (ctypes signatures, state tables, Ctx2 and Ctx3: the
  neutral calls made of the standard's functions, how its refusals name functions and states);
  calls2.py, calls3.py: the standard's calls of each function by name (valid, NULL, ...);
- suite.py: the register (each case once, with the standards it runs for);
- cases/: the cases written once, by topic (states.py, null.py, model_exchange.py, values.py,
  fmu_states.py); those of one standard in cases/fmi2_only.py and cases/fmi3_only.py;
- driver.py: the child-process entry point (python -m hostile.driver UNZIP_DIR CASE ...).
"""
