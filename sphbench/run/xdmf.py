"""An XDMF 3 file beside a result, so ParaView or VisIt open its snapshots as a time series of points.

The XDMF holds no data: every array is a reference into the result's HDF5 snapshots (``/snapshots/NNNNNN``),
written by file name relative to the XDMF (keep the two side by side). One temporal collection, one uniform
grid per snapshot: polyvertex topology (``/snapshots/vertices``), XY geometry (``xy``), and per-particle
scalars (u, v, rho, p, mass, id and, with several fluids, phase).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from sphbench.run.result import ResultFileError, RunResult, atomic_target

ATTRIBUTES = ("u", "v", "rho", "p", "mass", "id", "phase")


def _data_item(parent, h5name, path, dataset):
    kind = "Int" if np.issubdtype(dataset.dtype, np.integer) else "Float"
    ET.SubElement(parent, "DataItem", Dimensions=" ".join(map(str, dataset.shape)), DataType=kind,
                  Precision=str(dataset.dtype.itemsize), Format="HDF").text = f"{h5name}:{path}"


def xdmf_tree(result_path) -> ET.ElementTree:
    """The XDMF document of a result file's snapshots; ResultFileError if it has none."""
    result_path = Path(result_path)
    with RunResult.open_file(result_path) as f:
        group = f.get("snapshots")
        keys = sorted((k for k in group if k.isdigit()), key=int) if group is not None else []
        if not keys or "vertices" not in group:
            raise ResultFileError(f"{result_path}: no snapshots to show (run with --set snapshots=N, N >= 1, or "
                                  "a case that stores them)")
        root = ET.Element("Xdmf", Version="3.0")
        domain = ET.SubElement(root, "Domain")
        series = ET.SubElement(domain, "Grid", Name="particles", GridType="Collection", CollectionType="Temporal")
        vertices = group["vertices"]
        for key in keys:
            snap = group[key]
            if "xy" not in snap:
                raise ResultFileError(f"{result_path}: snapshot {key} has no xy positions (a format 1 file: "
                                      "rerun it with this version to view it)")
            grid = ET.SubElement(series, "Grid", Name=f"snapshot {key}", GridType="Uniform")
            ET.SubElement(grid, "Time", Value=repr(float(snap.attrs["time"])))
            topology = ET.SubElement(grid, "Topology", TopologyType="Polyvertex",
                                     NumberOfElements=str(vertices.shape[0]), NodesPerElement="1")
            _data_item(topology, result_path.name, "/snapshots/vertices", vertices)
            geometry = ET.SubElement(grid, "Geometry", GeometryType="XY")
            _data_item(geometry, result_path.name, f"/snapshots/{key}/xy", snap["xy"])
            for name in ATTRIBUTES:
                if name in snap:
                    attribute = ET.SubElement(grid, "Attribute", Name=name, AttributeType="Scalar", Center="Node")
                    _data_item(attribute, result_path.name, f"/snapshots/{key}/{name}", snap[name])
    ET.indent(root)
    return ET.ElementTree(root)


def companion_path(result_path) -> Path:
    """``RESULT.xdmf`` beside the result; never the result's own name (a result named ``r.xdmf``: ``r.xdmf.xdmf``)."""
    result_path = Path(result_path)
    out = result_path.with_suffix(".xdmf")
    return result_path.with_name(result_path.name + ".xdmf") if out.name == result_path.name else out


def write_xdmf(result_path, out=None) -> Path:
    """Write ``RESULT.xdmf`` beside the result (or at ``out``, which must be in the same folder and is not the
    result itself)."""
    result_path = Path(result_path)
    out = Path(out) if out else companion_path(result_path)
    if out.resolve() == result_path.resolve():
        raise ValueError(f"--xdmf: {out} is the result file itself; the XDMF goes beside it")
    if out.resolve().parent != result_path.resolve().parent:
        raise ValueError(f"--xdmf: {out} must be in the result's folder ({result_path.parent}): the XDMF "
                         "refers to the HDF5 file by name")
    tree = xdmf_tree(result_path)
    with atomic_target(out) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(b'<?xml version="1.0" ?>\n')
            tree.write(fh, encoding="utf-8", xml_declaration=False)
    return out
