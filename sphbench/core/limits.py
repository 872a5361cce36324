"""The CFL ranges that the scheme, the cases' parameters and the command line all check.

A module of its own, free of numba and numpy, so that the command line can read it while it parses.
"""

RUN_CFL_LIMIT = 2.0         # the largest CFL number a case's parameters and ``--cfl`` accept
STABILITY_CFL_LIMIT = 2.9   # the largest a scheme accepts: stability bisections probe up to it, just past
                            # classical RK4's own limit on the imaginary axis, 2 sqrt(2) = 2.83
