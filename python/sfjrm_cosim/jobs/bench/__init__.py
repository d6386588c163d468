"""The benchmark job (`python -m sfjrm_cosim bench`, `cargo xtask bench`): `job` runs it, `probe` measures
the time spent inside the FMUs from Python, `master` the native master against the fmpy one,
`rust_results` reads the native benchmark's results file and `report` writes results/bench.{md,json};
`cli` is its command line; `c/noop_fmi.c` the empty FMI functions `probe` compiles."""
