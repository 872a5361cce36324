"""The CUDA backend (numba-cuda): the solver's state resident on one GPU for a whole run."""
