"""Running a scene: the time loop and its state, checkpoints, probes (the cases' and the user's), the result
file with its XDMF companion, and run configurations from TOML.
"""
