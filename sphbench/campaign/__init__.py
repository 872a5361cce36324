"""Many runs: the results store, sweeps, the CFL stability bisection, the published report, plots and
animations.
"""
