"""The main job (`python -m sfjrm_cosim closed-loop`, `cargo xtask run`): `job` runs the paper's default
case through both interfaces, `tracking` the tracking run it ends with (results/closed_loop.*,
results/tracking.*)."""
