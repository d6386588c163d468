"""The sensor study (`python -m sfjrm_cosim sensor`, `cargo xtask sensor`): which eps an encoder allows
(`cli`, `job`)."""
