"""Which metrics are chaotic, and the measurements that found them so (``MetricSpec.chaotic``).

A metric is declared chaotic where its spread over round-off twins (``sphbench.run.twins``; max - min of the
twins' errors) exceeds 10 % of its bar, or, for a band (bar 0 on the distance outside it), where the spread
of its values exceeds 10 % of the band's width: one run's verdict is then not a property of the scheme.
Measured with ``benchmarks/ensemble_spread.py``; the numbers are in docs/results/ensembles.md.
"""

BEACH_BANDS = (
    "6 round-off twins at the ci rung dx = 0.05 m (2026-12-24, docs/results/ensembles.md): every band's values "
    "spread by 0.3-5.6 x the band's width (P10's first peak 3.2-25.8 mbar against [140, 210]); at dx = 0.025 m "
    "P10's first peak spans 5.5-90.7 mbar over five members perturbed at round-off and the run-up and crest "
    "speed change verdict between members (docs/results/beach_spread.md); single phase measured, two phase "
    "(the same breaking wave) taken as chaotic too")

BUBBLE_CENTROID = (
    "6 round-off twins at the ci rung dx = 0.2 m (2026-12-24, docs/results/ensembles.md): without an interface "
    "model the offset spans 0.009-0.141, 1.3 x its bar 0.1, and one twin of six fails it; with cohesion "
    "0.0006-0.0048, 4 % of the bar: not chaotic; chen (not measured) is taken as chaotic, as without a model")


def bubble_centroid(params) -> bool:
    """The bubble's centroid offset is chaotic unless cohesion holds the interface together (measured)."""
    return params["interface"] != "cohesion"


def chaotic_if(flag: bool, source: str = BEACH_BANDS) -> dict:
    """The ``MetricSpec`` keywords of a metric that is chaotic where ``flag`` is (a band of the beach)."""
    return {"chaotic": True, "chaotic_source": source} if flag else {}
