"""An XDMF 2 file beside the result so that ParaView (Xdmf reader) opens the flow fields on the
curvilinear grid: a temporal collection of 2DSMesh grids sharing the node coordinates (x_node, y_node,
z_node = bed at the nodes), with the snapshot fields as cell-centred attributes read by hyperslab from
the HDF5 file. Rewritten (atomically) after every snapshot, so it always matches the snapshots written.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr


def _hdf(h5name: str, dataset: str, dims: str, precision: int, number: str = "Float") -> str:
    return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" Format="HDF">'
            f'{h5name}:{dataset}</DataItem>')


def _slab(h5name: str, dataset: str, k: int, n: int, ni: int, nj: int, precision: int) -> str:
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{ni} {nj}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 3" Format="XML">{k} 0 0 1 1 1 1 {ni} {nj}</DataItem>'
            f'{_hdf(h5name, dataset, f"{n} {ni} {nj}", precision)}</DataItem>')


def xdmf_text(h5name: str, shape: tuple[int, int], fields, count: int, times, precision: int = 8) -> str:
    ni, nj = shape
    nodes = f"{ni + 1} {nj + 1}"
    name = quoteattr(h5name)
    lines = ['<?xml version="1.0" ?>', '<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>', '<Xdmf Version="2.0">', "<Domain>",
             f'<Grid Name="flow" GridType="Collection" CollectionType="Temporal"><Information Name="source" Value={name}/>']
    for k in range(count):
        lines.append(f'<Grid Name="snapshot_{k}" GridType="Uniform"><Time Value="{float(times[k])!r}"/>')
        lines.append(f'<Topology TopologyType="2DSMesh" Dimensions="{nodes}"/>')
        lines.append('<Geometry GeometryType="X_Y_Z">' + "".join(
            _hdf(h5name, f"/grid/{c}_node", nodes, 8) for c in "xyz") + "</Geometry>")
        lines.append(f'<Attribute Name="z_bed" AttributeType="Scalar" Center="Cell">'
                     f'{_hdf(h5name, "/grid/z_bed", f"{ni} {nj}", 8)}</Attribute>')
        for field in fields:
            lines.append(f'<Attribute Name="{field}" AttributeType="Scalar" Center="Cell">'
                         f'{_slab(h5name, f"/snapshots/{field}", k, count, ni, nj, precision)}</Attribute>')
        lines.append("</Grid>")
    lines += ["</Grid>", "</Domain>", "</Xdmf>", ""]
    return "\n".join(lines)


def write_xdmf(path: str | Path, h5name: str, shape, fields, count: int, times, precision: int = 8) -> None:
    """Write the XDMF for ``count`` snapshots of ``fields`` in ``h5name`` (a name relative to ``path``)."""
    path = Path(path)
    tmp = path.with_suffix(".xdmf.tmp")
    tmp.write_text(xdmf_text(h5name, shape, fields, count, times, precision), encoding="utf-8")
    os.replace(tmp, path)
