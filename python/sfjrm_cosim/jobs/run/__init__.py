"""`python -m sfjrm_cosim run`: one closed loop, co-simulated (`sfjrm_cosim.masters.cosim`) or as Model
Exchange (`sfjrm_cosim.masters.model_exchange`), written to a CSV; the whole job is its `cli`."""
