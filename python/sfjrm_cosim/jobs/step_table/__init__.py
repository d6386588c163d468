"""`python -m sfjrm_cosim step-table`: the error against the continuous-time reference for each
communication step, eps and reconstruction of y (`job`; results/step_table.md)."""
