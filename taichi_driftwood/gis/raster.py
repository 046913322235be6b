"""Rasters of map values (terrain, roughness) and their bilinear sampling at points.

Two formats: the ESRI ASCII grid (``.asc``; read here, no dependency; its CRS from a ``.prj`` beside
it when that names an EPSG code, else the scene's is assumed) and GeoTIFF (``.tif``, ``.tiff``; read
with rasterio, the optional extra ``gis``). Either becomes a :class:`Raster`: north-up pixels of size
dx x dy [m], the value of a pixel held at its centre, nodata as NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .crs import GisError, check_epsg, epsg_of_wkt

ASCII_SUFFIXES = (".asc",)
GEOTIFF_SUFFIXES = (".tif", ".tiff")
SUFFIXES = ASCII_SUFFIXES + GEOTIFF_SUFFIXES
_ASCII_KEYS = ("ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "dx", "dy",
               "nodata_value")


@dataclass(frozen=True, eq=False)
class Raster:
    path: str
    values: np.ndarray  # (nrows, ncols), row 0 the northernmost; NaN where the file holds nodata
    west: float  # x of the raster's west edge [m]
    north: float  # y of its north edge [m]
    dx: float  # pixel width [m]
    dy: float  # pixel height [m] (> 0; rows run south)
    epsg: int | None  # the CRS the file names, None if it names none

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(west, east, south, north) [m]."""
        nrows, ncols = self.values.shape
        return self.west, self.west + ncols * self.dx, self.north - nrows * self.dy, self.north

    def sample(self, x, y, what: str = "") -> np.ndarray:
        """Values at the points (x, y) [m], bilinear between the four pixel centres around each point
        (exact on a plane); within half a pixel of the raster's edge the edge pixels' values are held
        across. A GisError naming the file if a point lies outside the raster or needs a nodata pixel
        (``what``: what the points are, for the message)."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        west, east, south, north = self.extent
        outside = ~((x >= west) & (x <= east) & (y >= south) & (y <= north))
        if np.any(outside):
            k = np.flatnonzero(outside.ravel())[0]
            raise GisError(f"{self.path!r}: {int(outside.sum())} {what or 'points'} outside the raster (first at x = "
                           f"{x.ravel()[k]:.3f}, y = {y.ravel()[k]:.3f}); it covers x in [{west:.3f}, {east:.3f}], "
                           f"y in [{south:.3f}, {north:.3f}]")
        nrows, ncols = self.values.shape
        col = np.clip((x - west) / self.dx - 0.5, 0.0, ncols - 1.0)  # pixel-centre index space
        row = np.clip((north - y) / self.dy - 0.5, 0.0, nrows - 1.0)
        c0 = np.minimum(np.floor(col).astype(np.int64), max(ncols - 2, 0))
        r0 = np.minimum(np.floor(row).astype(np.int64), max(nrows - 2, 0))
        a, b = col - c0, row - r0
        c1, r1 = np.minimum(c0 + 1, ncols - 1), np.minimum(r0 + 1, nrows - 1)
        v = self.values
        corners = [(v[r0, c0], (1 - a) * (1 - b)), (v[r0, c1], a * (1 - b)), (v[r1, c0], (1 - a) * b), (v[r1, c1], a * b)]
        nodata = np.zeros(x.shape, dtype=bool)
        for value, weight in corners:
            nodata |= np.isnan(value) & (weight > 0)
        if np.any(nodata):
            k = np.flatnonzero(nodata.ravel())[0]
            raise GisError(f"{self.path!r}: {int(nodata.sum())} {what or 'points'} on nodata pixels (first at x = "
                           f"{x.ravel()[k]:.3f}, y = {y.ravel()[k]:.3f}); fill the holes in the raster there")
        return sum(np.where(weight > 0, value, 0.0) * weight for value, weight in corners)


def read_raster(path: str | Path, epsg: int | None = None) -> Raster:
    """The raster in ``path`` (.asc, .tif, .tiff), its CRS checked against ``epsg`` when given."""
    path = Path(path)
    where = repr(str(path))
    if not path.is_file():
        raise GisError(f"{where}: no such file")
    if path.suffix.lower() in ASCII_SUFFIXES:
        raster = _read_ascii(path)
    elif path.suffix.lower() in GEOTIFF_SUFFIXES:
        raster = _read_geotiff(path)
    else:
        raise GisError(f"{where}: allowed suffixes are {', '.join(SUFFIXES)}")
    if epsg is not None:
        check_epsg(raster.epsg, epsg, where)
    return raster


def _read_ascii(path: Path) -> Raster:
    """An ESRI ASCII grid: a header of ``key value`` lines (ncols, nrows, xllcorner or xllcenter,
    yllcorner or yllcenter, cellsize or dx and dy, optional NODATA_value), then nrows rows of ncols
    values, the northernmost first."""
    where = repr(str(path))
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except (UnicodeDecodeError, OSError) as err:
        raise GisError(f"{where}: not an ESRI ASCII grid ({err})") from None
    header = {}
    body = 0
    for body, line in enumerate(lines):
        words = line.split()
        if not words or not words[0][0].isalpha():
            break
        name = words[0].lower()
        if name not in _ASCII_KEYS or len(words) != 2:
            raise GisError(f"{where}: header line {body + 1} {line.strip()[:40]!r} is not one of "
                           f"{', '.join(_ASCII_KEYS)} with a value")
        try:
            header[name] = float(words[1])
        except ValueError:
            raise GisError(f"{where}: header {name} = {words[1]!r} is not a number") from None
    for name in ("ncols", "nrows"):
        if name not in header or header[name] < 1 or header[name] != int(header[name]):
            raise GisError(f"{where}: header needs {name}, a whole number >= 1")
    ncols, nrows = int(header["ncols"]), int(header["nrows"])
    dx = header.get("cellsize", header.get("dx"))
    dy = header.get("cellsize", header.get("dy"))
    if dx is None or dy is None or not (dx > 0 and dy > 0):
        raise GisError(f"{where}: header needs cellsize (or dx and dy) > 0")
    corner = {"x": None, "y": None}
    for axis, size in (("x", dx), ("y", dy)):
        if f"{axis}llcorner" in header:
            corner[axis] = header[f"{axis}llcorner"]
        elif f"{axis}llcenter" in header:
            corner[axis] = header[f"{axis}llcenter"] - 0.5 * size
        else:
            raise GisError(f"{where}: header needs {axis}llcorner or {axis}llcenter")
    try:
        values = np.array(" ".join(lines[body:]).split(), dtype=np.float64)
    except ValueError as err:
        raise GisError(f"{where}: the values after the header are not all numbers ({err})") from None
    if values.size != nrows * ncols:
        raise GisError(f"{where}: holds {values.size} values; the header's nrows x ncols = {nrows} x {ncols} = "
                       f"{nrows * ncols}")
    values = values.reshape(nrows, ncols)
    if "nodata_value" in header:
        values[values == header["nodata_value"]] = np.nan
    prj = path.with_suffix(".prj")
    epsg = epsg_of_wkt(prj.read_text(errors="replace")) if prj.is_file() else None
    return Raster(str(path), values, corner["x"], corner["y"] + nrows * dy, dx, dy, epsg)


def _read_geotiff(path: Path) -> Raster:
    """Band 1 of a north-up GeoTIFF, with rasterio (the optional extra ``gis``)."""
    where = repr(str(path))
    try:
        import rasterio
    except ImportError:
        raise GisError(f"{where}: reading GeoTIFF needs rasterio: pip install 'taichi_driftwood[gis]' "
                       f"(or convert it to an ESRI ASCII grid, .asc)") from None
    try:
        with rasterio.open(path) as src:
            t = src.transform
            values = src.read(1, masked=True).astype(np.float64).filled(np.nan)
            epsg = src.crs.to_epsg() if src.crs is not None else None
    except rasterio.errors.RasterioError as err:
        raise GisError(f"{where}: not a readable GeoTIFF ({err})") from None
    if t.b != 0 or t.d != 0 or not (t.a > 0 and t.e < 0):
        raise GisError(f"{where}: pixels are rotated or not north-up (transform {tuple(t)[:6]}); warp it north-up "
                       f"(gdalwarp)")
    return Raster(str(path), values, t.c, t.f, t.a, -t.e, epsg)
