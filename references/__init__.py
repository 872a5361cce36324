"""Reference solutions and measured data, independent of the SPH solver."""
