"""Wu's self-similar liquid-wedge impact (the jet case's reference), one module per concern:

* :mod:`references.wu.jet` -- the reference as the suite uses it (:class:`WuJet`: jet angle, pressure on the
  wall, peak), with its disk cache;
* :mod:`references.wu.solver` -- the nonlinear self-similar boundary-value problem and its iteration;
* :mod:`references.wu.bem` -- the boundary-element panels and influence coefficients it is solved with.
"""
