"""Reproduction of the paper's section 5 (Figs. 4-16) through the two FMUs: `python -m sfjrm_cosim paper`
(`cli`, `job`)."""
