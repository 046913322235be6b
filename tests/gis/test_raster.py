"""Terrain rasters: bilinear sampling is exact on a plane, in both formats; points outside the raster,
on nodata or in another CRS are refused in one line naming the file."""

import sys

import numpy as np
import pytest

from taichi_driftwood.gis import GisError, read_raster
from rivers import EPSG, UTM, pixel_centres, write_ascii

CELL = 2.5
SHAPE = (7, 11)  # rows, columns


def plane(x, y):
    return 12.0 - 0.004 * (x - UTM[0]) + 0.0015 * (y - UTM[1])


def planar(tmp_path, name="dem.asc", nodata=None):
    west, south = UTM[0] - 3.0, UTM[1] + 1.0
    x, y = pixel_centres(west, south, CELL, SHAPE)
    write_ascii(tmp_path / name, west, south, CELL, plane(x, y), nodata)
    return tmp_path / name, (west, south)


def inside_points(west, south, n=200, seed=1):
    """Points between the outermost pixel centres (where all four neighbours are true pixels)."""
    rng = np.random.default_rng(seed)
    x = west + CELL * (0.5 + (SHAPE[1] - 1) * rng.random(n))
    y = south + CELL * (0.5 + (SHAPE[0] - 1) * rng.random(n))
    return x, y


def test_ascii_grid_sampling_is_exact_on_a_plane(tmp_path):
    path, (west, south) = planar(tmp_path)
    raster = read_raster(path, EPSG)
    assert raster.extent == pytest.approx((west, west + SHAPE[1] * CELL, south, south + SHAPE[0] * CELL), abs=1e-9)
    x, y = inside_points(west, south)
    assert np.max(np.abs(raster.sample(x, y) - plane(x, y))) < 1e-9
    x, y = pixel_centres(west, south, CELL, SHAPE)  # at a pixel centre: the pixel's own value
    assert np.array_equal(raster.sample(x, y), raster.values)


def test_geotiff_sampling_is_exact_on_a_plane_and_its_crs_is_checked(tmp_path):
    rasterio = pytest.importorskip("rasterio")  # the optional extra gis
    from_origin = pytest.importorskip("rasterio.transform").from_origin
    west, north = UTM[0] - 3.0, UTM[1] + 1.0 + SHAPE[0] * CELL
    x, y = pixel_centres(west, north - SHAPE[0] * CELL, CELL, SHAPE)
    with rasterio.open(tmp_path / "dem.tif", "w", driver="GTiff", height=SHAPE[0], width=SHAPE[1], count=1,
                       dtype="float64", crs=f"EPSG:{EPSG}", transform=from_origin(west, north, CELL, CELL)) as dst:
        dst.write(plane(x, y), 1)
    raster = read_raster(tmp_path / "dem.tif", EPSG)
    assert raster.epsg == EPSG
    px, py = inside_points(west, north - SHAPE[0] * CELL)
    assert np.max(np.abs(raster.sample(px, py) - plane(px, py))) < 1e-9
    with pytest.raises(GisError, match=r"dem\.tif.*in EPSG:32654, the scene's crs\.epsg is 32655"):
        read_raster(tmp_path / "dem.tif", EPSG + 1)


def test_geotiff_without_rasterio_names_the_extra(tmp_path, monkeypatch):
    (tmp_path / "dem.tif").write_bytes(b"II*\x00")
    monkeypatch.setitem(sys.modules, "rasterio", None)  # import rasterio now raises ImportError
    with pytest.raises(GisError, match=r"dem\.tif.*needs rasterio: pip install 'taichi_driftwood\[gis\]'"):
        read_raster(tmp_path / "dem.tif", EPSG)


def test_points_outside_the_raster_are_refused(tmp_path):
    path, (west, south) = planar(tmp_path)
    raster = read_raster(path, EPSG)
    with pytest.raises(GisError, match=r"dem\.asc.*1 cell centres outside the raster \(first at x = 499996\.500"):
        raster.sample(np.array([west + 1.0, west - 0.5]), np.array([south + 1.0, south + 1.0]), what="cell centres")


def test_nodata_next_to_a_point_is_refused_and_far_from_it_is_not(tmp_path):
    west, south = UTM[0] - 3.0, UTM[1] + 1.0
    x, y = pixel_centres(west, south, CELL, SHAPE)
    z = plane(x, y)
    z[0, 0] = -9999.0  # the north-west pixel
    write_ascii(tmp_path / "dem.asc", west, south, CELL, z, nodata=-9999.0)
    raster = read_raster(tmp_path / "dem.asc")
    assert np.isnan(raster.values[0, 0])
    far = (x[-1, -1], y[-1, -1])
    assert raster.sample(*far) == pytest.approx(plane(*far), abs=1e-9)
    with pytest.raises(GisError, match=r"dem\.asc.*1 points on nodata pixels"):
        raster.sample(x[0, 0] + 0.3 * CELL, y[0, 0] - 0.3 * CELL)


def test_an_ascii_grid_in_another_crs_is_refused_by_its_prj(tmp_path):
    path, _ = planar(tmp_path)
    path.with_suffix(".prj").write_text('PROJCS["WGS 84 / UTM zone 53N",GEOGCS["WGS 84",AUTHORITY["EPSG","4326"]],'
                                        'AUTHORITY["EPSG","32653"]]')
    assert read_raster(path).epsg == 32653
    with pytest.raises(GisError, match=r"dem\.asc.*in EPSG:32653, the scene's crs\.epsg is 32654; reproject"):
        read_raster(path, EPSG)


@pytest.mark.parametrize("text, message", [
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n", r"holds 3 values; .* = 4"),
    ("ncols 2\nnrows 2\nxllcorner 0\ncellsize 1\n1 2 3 4\n", r"header needs yllcorner or yllcenter"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2 3 4\n", r"cellsize \(or dx and dy\) > 0"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 x 4\n", r"not all numbers"),
])
def test_malformed_ascii_grids_are_refused_in_one_line(tmp_path, text, message):
    (tmp_path / "bad.asc").write_text(text)
    with pytest.raises(GisError, match=r"bad\.asc.*" + message) as err:
        read_raster(tmp_path / "bad.asc")
    assert "\n" not in str(err.value)
