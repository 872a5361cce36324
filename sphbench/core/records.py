"""The records the compiled kernels take: a few named tuples of arrays and scalars instead of long argument lists.

numba compiles a named tuple like a tuple (no cost per access), so a kernel reads ``particles.rho[b]`` as it
would read an argument. An optional input is ``None`` where the scene does not use it; the pair terms see that
in the record's type and compile without it (``sphbench.core.specialise``), so a new input is a new field, not
a new position in every kernel.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import fields

from sphbench.core.scheme import Coefficients


def record(name: str, field_names, doc: str):
    """A named tuple type of this module with its docstring: one record."""
    kind = namedtuple(name, field_names, module=__name__)
    kind.__doc__ = doc
    return kind


Sorted = record("Sorted", "n_fluid rank order x y u v rho p vol",
    "Fluid particles and ghosts sorted by cell: ``order`` maps a sorted slot to its combined index (fluid first, "
    "then ghosts), fluid particle i sits at ``rank[i]``; the fields of every slot.")

Cells = record("Cells", "start xmin ymin size ncx ncy",
    "The cell list over ncx x ncy cells of ``size`` from (xmin, ymin) (``neighbours.build_cell_list``).")

Support = record("Support", "eps kind radius",
    "The kernel: smoothing length eps, its kind (``kernels.GAUSSIAN``, ``WENDLAND``), its support radius.")

# What an evaluation gives the pair terms (the sorted particles' arrays), then what the scene fixes, then the
# scheme's coefficients (``scheme.Coefficients``, several phases' flattened): a coefficient the scheme adds is a
# field here with no edit.
EVALUATION_FIELDS = ("sound_speed", "grad_x", "grad_y", "fluid_tags", "tags", "phase")
SCENE_FIELDS = ("gx", "gy", "budget", "table", "cohesion", "pair_viscosity", "phase_delta")
Terms = record("Terms", EVALUATION_FIELDS + SCENE_FIELDS
               + tuple(f.name for f in fields(Coefficients) if f.name != "multiphase"),
"""The inputs of the pair terms (``sphbench.core.terms``), built by ``SceneTerms``; None where unused.

Flat (arrays, numbers and None, no record inside): numba's parallel loops cannot take a tuple inside a tuple.
  sound_speed     the sound speed of every sorted particle (the Rusanov flux)
  grad_x, grad_y  the renormalised density gradient of every sorted particle (delta-SPH)
  fluid_tags, tags  Guilcher's convex-corner rule (``Visibility``)
  phase           the phase of every sorted particle (several phases), with per phase ``cohesion`` (a) and
                  ``phase_delta`` (delta c0 eps), per pair of phases ``pair_viscosity`` (alpha eps c_kl rho_kl)
  gx, gy          gravity
  budget          True: the pairs' powers into the fluid's energy (walls, viscosity, diffusion)
  table           the phases' EOS rows (``phases.eos_table``; one row for one fluid); always given
and every field of ``scheme.Coefficients`` but ``multiphase``: ``viscosity`` (alpha eps c0 rho0 for one phase,
1 for several, whose pairs have theirs in ``pair_viscosity``), ``delta`` (delta c0 eps), ``plain_gradient``...""")


class SceneTerms:
    """The ``Terms`` of one scene less an evaluation's arrays: the scheme's ``coefficients``, the EOS rows
    ``table``, ``gravity`` (gx, gy) and ``budget`` (True or None), fixed once, so that an evaluation's record is
    one tuple's construction (field by field, by name, it took 2.2 us an evaluation)."""

    def __init__(self, coefficients: Coefficients, table, gravity=None, budget=None):
        gx, gy = (None, None) if gravity is None else gravity
        fixed = {name: getattr(coefficients, name) for name in Terms._fields if hasattr(coefficients, name)}
        fixed.update(gx=gx, gy=gy, budget=budget, table=table, cohesion=None, pair_viscosity=None, phase_delta=None)
        per_phase = coefficients.multiphase
        if per_phase is not None:
            fixed.update(cohesion=per_phase.cohesion, pair_viscosity=per_phase.viscosity, phase_delta=per_phase.delta)
            if fixed["viscosity"] is not None:
                fixed["viscosity"] = 1.0   # each pair's coefficient is its phases' (pair_viscosity)
        self._fixed = tuple(fixed[name] for name in Terms._fields[len(EVALUATION_FIELDS):])

    def of(self, sound_speed=None, gradient=None, visibility=None, phase=None) -> Terms:
        """The ``Terms`` of one evaluation, given its inputs (each None where unused): the sorted particles'
        ``sound_speed``, delta-SPH's ``gradient`` (x, y), ``visibility`` a ``Visibility``, ``phase`` (several
        phases)."""
        grad_x, grad_y = (None, None) if gradient is None else gradient
        fluid_tags, tags = (None, None) if visibility is None else visibility
        return Terms(sound_speed, grad_x, grad_y, fluid_tags, tags, phase, *self._fixed)


Selection = record("Selection", "phase fluid_tags tags",
    "Which neighbours a sum counts: those of the particle's own phase (``phase`` of the sorted particles; None: "
    "all), and those Guilcher's rule lets it see (``fluid_tags``, ``tags`` as in ``Visibility``; None without "
    "convex corners).")

Visibility = record("Visibility", "fluid_tags tags",
    "Guilcher's convex-corner rule: the zone tag of every fluid particle, and the tag of every sorted particle "
    "(-1: seen by all); a tagged ghost is seen only from its own zone.")

Fluid = record("Fluid", "x y u v rho vol", "The fluid particles' fields in fluid order, with their volumes m / rho.")

Walls = record("Walls", "origin tangent normal length velocity acceleration cc_point cc_walls",
    "The walls at one instant (``walls.WallSet.at``): per wall its origin, unit tangent and normal (rows), "
    "length, velocity and acceleration; the convex corners' points and their two walls.")

Emission = record("Emission", "radius gx gy table",
    "How ghosts are emitted: for fluid within ``radius`` of a wall, their densities hydrostatic under gravity "
    "(gx, gy) through the phases' EOS rows (``phases.eos_table``).")

Ghosts = record("Ghosts", "x y u v rho vol source tag map",
    "The ghosts (``walls.generate_ghosts``): their fields, the fluid particle each mirrors, its visibility tag "
    "(-1: seen by all) and its density-gradient map (rows m00 m01 m10 m11 b0 b1: grad rho_g = M grad rho_source + "
    "b; no rows without delta-SPH).")

Limits = record("Limits", "rho_lo rho_hi max_mach xmin xmax ymin ymax",
    "The stability monitor's bounds: the density band rho / rho0, the Mach number |u| / c0 (both of each "
    "particle's phase), the domain.")
