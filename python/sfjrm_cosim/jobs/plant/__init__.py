"""`python -m sfjrm_cosim plant`: the plant alone in open loop (`job`; results/plant_open_loop.*)."""
