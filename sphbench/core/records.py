"""The records the compiled kernels take: a few named tuples of arrays and scalars instead of long argument lists.

numba compiles a named tuple like a tuple (no cost per access), so a kernel reads ``particles.rho[b]`` as it
would read an argument. An optional input is ``None`` where the scene does not use it; the pair terms see that
in the record's type and compile without it (``sphbench.core.specialise``), so a new input is a new field, not
a new position in every kernel.
"""

from __future__ import annotations

from collections import namedtuple

Sorted = namedtuple("Sorted", "n_fluid rank order x y u v rho p vol")
Sorted.__doc__ = ("Fluid particles and ghosts sorted by cell: ``order`` maps a sorted slot to its combined index "
                  "(fluid first, then ghosts), fluid particle i sits at ``rank[i]``; the fields of every slot.")

Cells = namedtuple("Cells", "start xmin ymin size ncx ncy")
Cells.__doc__ = "The cell list over ncx x ncy cells of ``size`` from (xmin, ymin) (``neighbours.build_cell_list``)."

Support = namedtuple("Support", "eps kind radius")
Support.__doc__ = "The kernel: smoothing length eps, its kind (``kernels.GAUSSIAN``, ``WENDLAND``), its support radius."

Terms = namedtuple("Terms", "gx gy sound_speed delta grad_x grad_y viscosity fluid_tags tags budget table phase "
                             "cohesion pair_viscosity phase_delta plain")
Terms.__doc__ = """The inputs of the pair terms (``sphbench.core.terms``), built by ``terms``; None where unused.

Flat (arrays, numbers and None, no record inside): numba's parallel loops cannot take a tuple inside a tuple.
  gx, gy          gravity
  sound_speed     the sound speed of every sorted particle (the Rusanov flux)
  delta           delta c0 eps (delta-SPH), with grad_x, grad_y the renormalised density gradient of every
                  sorted particle
  viscosity       alpha eps c0 rho0 (one phase; 1 for several, whose pairs have theirs in ``pair_viscosity``)
  fluid_tags, tags  Guilcher's convex-corner rule (``Visibility``)
  budget          True: the pairs' powers into the fluid's energy (walls, viscosity, diffusion)
  table           the phases' EOS rows (``phases.eos_table``; one row for one fluid); always given
  phase           the phase of every sorted particle (several phases), with per phase ``cohesion`` (a) and
                  ``phase_delta`` (delta c0 eps), per pair of phases ``pair_viscosity`` (alpha eps c_kl rho_kl)
  plain           True: Chen et al.'s plain pressure gradient -1/rho_i sum_j P_j grad W V_j"""


def terms(table, gravity=None, sound_speed=None, delta=None, viscosity=None, visibility=None, budget=None,
          multiphase=None, plain=None) -> Terms:
    """The ``Terms`` of a scene's evaluation, from its inputs (each None where unused): ``gravity`` (gx, gy),
    ``delta`` a ``DeltaSPH``, ``visibility`` a ``Visibility``, ``multiphase`` a ``Multiphase``."""
    gx, gy = (None, None) if gravity is None else gravity
    coefficient, grad_x, grad_y = (None, None, None) if delta is None else delta
    fluid_tags, tags = (None, None) if visibility is None else visibility
    phase, cohesion, pair_viscosity, phase_delta = (None,) * 4 if multiphase is None else multiphase
    if multiphase is not None and viscosity is not None:
        viscosity = 1.0   # each pair's coefficient is its phases' (pair_viscosity)
    return Terms(gx, gy, sound_speed, coefficient, grad_x, grad_y, viscosity, fluid_tags, tags, budget, table, phase,
                 cohesion, pair_viscosity, phase_delta, plain)


Selection = namedtuple("Selection", "phase fluid_tags tags")
Selection.__doc__ = ("Which neighbours a sum counts: those of the particle's own phase (``phase`` of the sorted "
                     "particles; None: all), and those Guilcher's rule lets it see (``fluid_tags``, ``tags`` as in "
                     "``Visibility``; None without convex corners).")

DeltaSPH = namedtuple("DeltaSPH", "coefficient grad_x grad_y")
DeltaSPH.__doc__ = "delta c0 eps, and the renormalised density gradient (x, y) of every sorted particle."

Multiphase = namedtuple("Multiphase", "phase cohesion viscosity delta")
Multiphase.__doc__ = ("The phase of every sorted particle; per phase the cohesion coefficient a and delta c0 eps; "
                      "per pair of phases the viscosity coefficient alpha eps c_kl rho_kl.")

Visibility = namedtuple("Visibility", "fluid_tags tags")
Visibility.__doc__ = ("Guilcher's convex-corner rule: the zone tag of every fluid particle, and the tag of every "
                      "sorted particle (-1: seen by all); a tagged ghost is seen only from its own zone.")
