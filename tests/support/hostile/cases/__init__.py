"""The hostile cases, each written once (by topic: states.py, null.py, model_exchange.py,
values.py, fmu_states.py) against the neutral calls of a Ctx (fmi2.Ctx2, fmi3.Ctx3)
and run for both standards where it applies (suite.case(..., fmi=...)); those of one standard in
fmi2_only.py and fmi3_only.py.

The expected behaviour is the contract of README.md, "How the FMUs behave towards a master", and
each standard's state tables (fmi2.py, fmi3.py): Error for a call in a state the table forbids and
for illegal arguments, a message naming the function, the instance unchanged (its serialized FMU
state the same bytes) and usable after. An instance refuses every function of the other interface
and of the other standard."""
