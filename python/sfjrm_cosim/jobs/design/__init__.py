"""`python -m sfjrm_cosim design`: the controller settings that work with a given encoder, sample
period, clamp and parameter uncertainty, searched by scipy's differential evolution on Dask and
verified on fresh parameter sets (docs/design.md). `cli` is its command line, `request` the hardware
it asks for, `job` the job."""
