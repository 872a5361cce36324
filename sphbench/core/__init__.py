"""The solver: kernels, equations of state, phases, neighbour search, walls and ghosts, the pair loops, the
feature set, the right-hand side, RK4 and the stability monitor, and the scene they run.
"""
