"""The sections of a scene file, one frozen dataclass each; every key documents itself (see spec.key).

Checks that need one section only live in the section's ``check``; checks across sections and
against the channel geometry live in :mod:`taichi_driftwood.build.validate`.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import ClassVar

from ..kinds import BANKS, SIDES, BoundaryKind, Limiter, Turbulence
from .errors import SceneError
from .presets import DEFAULT, LOG_DIAMETER_DEFAULT, PRESETS
from .spec import REQUIRED, join, key

MAX_DIAMETER = 5  # [m] the thickest log element
MIN_KEPT_FRACTION = 1e-3  # a truncated length distribution must keep this much of its draws

SNAPSHOT_FIELDS = ("h", "z_s", "u", "v")
AUTO = "auto"
AUTO_MAX_SUBSTEPS = 400  # dem.substeps = 'auto': the coupled flow step is at most this many DEM steps
# A key a preset sets has the default preset's value as its default: what runs when the scene does not say.
PRESET_DEFAULT = PRESETS[DEFAULT]
NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
NAME_LENGTH = 200  # characters: OUT/<name>.checkpoint.h5 stays within a file system's 255-byte names


@dataclass(frozen=True, kw_only=True)
class SceneInfo:
    name: str = key(doc="name of the scene; the result is written to OUT/<name>.h5 (letters, digits, _ . -)")
    description: str = key("", doc="free text, stored with the result")

    def check(self, path, given):
        if not NAME_PATTERN.match(self.name):
            raise SceneError(join(path, "name"), self.name,
                             "must start with a letter or digit and hold only letters, digits, '_', '.', '-'")
        if len(self.name) > NAME_LENGTH:
            raise SceneError(join(path, "name"), f"{self.name[:20]}...", f"{len(self.name)} characters; allowed at "
                                                                         f"most {NAME_LENGTH} (the result's file name)")


@dataclass(frozen=True, kw_only=True)
class NumericsConfig:
    preset: str = key(DEFAULT, doc="named set of numerical choices (grid spacing, flow order and Courant number, "
                                      "DEM step, substeps and contact law, element spacing, precision; table below), "
                                      "laid under the scene: keys written in the scene win", choices=tuple(PRESETS))


@dataclass(frozen=True, kw_only=True)
class RuntimeConfig:
    arch: str = key("cpu", doc="Taichi backend (the CLI's --arch overrides it)", choices=("cpu", "cuda", "vulkan", "gpu"))
    precision: str = key(PRESET_DEFAULT["runtime"]["precision"], doc="float type of every real field (--precision overrides it)", choices=("f64", "f32"))
    threads: int | None = key(None, doc="CPU threads (default: all cores)", ge=1, le=1024)


@dataclass(frozen=True, kw_only=True)
class GridConfig:
    KINDS: ClassVar = {
        "straight": {"length": REQUIRED, "width": REQUIRED, "ds": None, "aspect": None, "nj": REQUIRED,
                     "heading_deg": 0.0},
        "bend": {"upstream_length": REQUIRED, "radius": REQUIRED, "angle_deg": REQUIRED,
                 "downstream_length": REQUIRED, "width": REQUIRED, "ds": None, "aspect": None, "nj": REQUIRED},
        "sine_meander": {"wavelength": REQUIRED, "max_angle_deg": REQUIRED, "n_bends": REQUIRED,
                         "width": REQUIRED, "ds": None, "aspect": None, "nj": REQUIRED},
        "centreline": {"points": REQUIRED, "width": REQUIRED, "ds": None, "aspect": None, "nj": REQUIRED},
        "file": {"file": REQUIRED},
        "banks": {"banks": REQUIRED, "ds": None, "aspect": None, "nj": REQUIRED},
    }
    kind: str = key(doc="grid generator", choices=tuple(KINDS))
    width: float | None = key(None, doc="channel width", unit="m", gt=0, le=1e5)
    ds: float | None = key(None, doc="cell length along the channel (the cell count is reach length / ds, rounded); "
                                     "absent: aspect x width / nj", unit="m", gt=0, le=1e4)
    aspect: float | None = key(None, doc="cell length along / cell width across, ds / (width / nj): the scale-free "
                                         "spacing a preset sets; used only where ds is not given (where it is, "
                                         "the validated scene holds ds's aspect)", gt=0, le=1e3)
    nj: int | None = key(None, doc="number of cells across the channel (the preset gives it where the scene does not)",
                         ge=1, le=10000)
    length: float | None = key(None, doc="straight: reach length", unit="m", gt=0, le=1e6)
    heading_deg: float | None = key(None, doc="straight: direction of the channel from +x, anticlockwise",
                                    unit="deg", ge=-360, le=360)
    upstream_length: float | None = key(None, doc="bend: straight reach before the bend", unit="m", ge=0, le=1e6)
    radius: float | None = key(None, doc="bend: centreline radius of the bend (> width/2)", unit="m", gt=0, le=1e6)
    angle_deg: float | None = key(None, doc="bend: angle the bend turns (> 0 turns left, inner bank eta_max)",
                                  unit="deg", ge=-359, le=359)
    downstream_length: float | None = key(None, doc="bend: straight reach after the bend", unit="m", ge=0, le=1e6)
    wavelength: float | None = key(None, doc="sine_meander: channel length of one meander (two bends)",
                                   unit="m", gt=0, le=1e6)
    max_angle_deg: float | None = key(None, doc="sine_meander: largest angle of the channel to the valley axis",
                                      unit="deg", gt=0, le=120)
    n_bends: int | None = key(None, doc="sine_meander: number of bends (half wavelengths)", ge=1, le=1000)
    points: tuple[tuple[float, float], ...] | None = key(
        None, doc="centreline: polyline [[x, y], ...] of the channel centre, downstream order", unit="m", min_items=2)
    file: str | None = key(None, doc="file: .npz or .h5 with node arrays x_node, y_node (ni+1, nj+1), or an iRIC "
                                     "grid CSV (I, J, X, Y, N_Elevation; docs/rivers.md); relative to the scene file")
    banks: str | None = key(None, doc="banks: GeoJSON (or shapefile, with the extra gis) of the left and right bank lines (LineStrings with property "
                                      "bank = 'left' or 'right', digitised downstream, in crs.epsg), or of the "
                                      "centreline alone (bank = 'centre', width [m]: a number or one per vertex); "
                                      "the grid is generated between the banks (docs/rivers.md); relative to the "
                                      "scene file")

    def check(self, path, given):
        if self.kind == "bend" and not self.radius > 0.5 * self.width:
            raise SceneError(join(path, "radius"), self.radius,
                             f"must exceed grid.width/2 = {0.5 * self.width:g} m or the inner-bank cells invert")
        if self.kind == "bend" and self.angle_deg == 0:
            raise SceneError(join(path, "angle_deg"), self.angle_deg, "a bend must turn; use kind = 'straight'")
        if self.kind == "banks" and self.ds is None and self.aspect is None:
            raise SceneError(join(path, "ds"), None, "required when grid.kind = 'banks': give grid.ds, or grid.aspect "
                                                     "(cell length / mean cell width across)")
        if self.kind not in ("file", "banks"):
            return self._with_cell_length(path)

    def _with_cell_length(self, path):
        """ds and aspect both filled in: ds = aspect x width / nj where ds is not given; where it is, ds
        wins and aspect is its ds / (width / nj) (so a validated scene with nj changed keeps its ds)."""
        from dataclasses import replace
        cell_width = self.width / self.nj
        if self.ds is None and self.aspect is None:
            raise SceneError(join(path, "ds"), None, f"required when {join(path, 'kind')} = {self.kind!r}: give "
                                                     f"grid.ds, or grid.aspect (cell length / cell width across)")
        if self.ds is None:
            return replace(self, ds=self.aspect * cell_width)
        aspect = self.ds / cell_width
        if self.aspect is not None and abs(self.aspect - aspect) <= 1e-12 * aspect:
            return self  # the aspect ds was derived from (a validated scene read back): kept bit for bit
        return replace(self, aspect=aspect)


@dataclass(frozen=True, kw_only=True)
class CrsConfig:
    epsg: int = key(doc="EPSG code of the projected CRS (in metres) of the scene's map coordinates (grid.points, "
                        "pier x, y, crs.origin) and of its GIS files, each file's own CRS checked against it; stored "
                        "with the result", ge=1024, le=999999)
    origin: tuple[float, float] | None = key(
        None, doc="map coordinates [x, y] of the local origin: the solver, and the result, work in x - origin "
                  "(so f32 keeps millimetres on a UTM-sized river); absent: the south-west corner of the grid's "
                  "bounding box rounded down to whole kilometres", unit="m")


@dataclass(frozen=True, kw_only=True)
class PointBarConfig:
    side: str = key(doc="bank the bar leans on (eta_max is the inner bank of a left-turning bend)", choices=BANKS)
    height: float = key(doc="bar crest above the sloping bed", unit="m", gt=0, le=100)
    width_fraction: float = key(doc="fraction of the channel width the bar covers", gt=0, le=1)
    s_start: float = key(doc="centreline distance where the bar starts", unit="m", ge=0)
    s_end: float = key(doc="centreline distance where the bar ends", unit="m", gt=0)
    ramp: float = key(5.0, doc="length of the linear ramps at its ends and across its edge", unit="m", ge=0, le=1e4)

    def check(self, path, given):
        if not self.s_end > self.s_start:
            raise SceneError(join(path, "s_end"), self.s_end, f"must exceed s_start = {self.s_start:g} m")


@dataclass(frozen=True, kw_only=True)
class BedConfig:
    slope: float = key(0.0, doc="bed slope down the centreline (drop per metre); with bed.file only the default "
                                "normal-depth slope", ge=-0.5, le=0.5)
    z_outlet: float = key(0.0, doc="bed elevation at the outlet section", unit="m", ge=-1e4, le=1e4)
    point_bar: tuple[PointBarConfig, ...] = key((), doc="raised bars along a bank ([[bed.point_bar]] tables)")
    file: str | None = key(None, doc="bed from an .npz/.h5 array z_bed (or z_b) of shape (ni, nj), or an iRIC grid "
                                     "CSV (its node elevations averaged to the cells), instead of slope and bars; "
                                     "relative to the scene file")
    manning: float = key(0.03, doc="Manning roughness n, uniform (0: frictionless)", unit="s/m^(1/3)", ge=0, le=0.5)
    bank_friction: bool = key(False, doc="Manning friction on the banks too: the bed shear takes the hydraulic radius "
                                         "R = A/P of each cross-section, P the wetted bed width plus the depth at each "
                                         "wall bank (flumes, narrow channels); false: R = h (a wide channel)")
    manning_file: str | None = key(None, doc="Manning n per cell from an .npz/.h5 array manning (or n) of shape "
                                             "(ni, nj), or an iRIC grid CSV's C_roughness_cell, n >= 0 (0: "
                                             "frictionless); replaces bed.manning")
    raster: str | None = key(None, doc="bed from a terrain raster in crs.epsg (.asc ESRI ASCII grid; .tif GeoTIFF "
                                       "with the extra gis) sampled bilinearly at the cell centres, instead of "
                                       "slope and bars; relative to the scene file")
    manning_raster: str | None = key(None, doc="Manning n per cell sampled like bed.raster from a raster of n "
                                               "(.asc, .tif), n >= 0; replaces bed.manning")
    manning_polygons: str | None = key(None, doc="land cover: GeoJSON (or shapefile, with the extra gis) of Polygon or MultiPolygon features with "
                                                 "property manning (n >= 0), in crs.epsg; each cell whose centre "
                                                 "lies in one takes its n (the last feature listed where they "
                                                 "overlap), the others keep bed.manning, manning_file or "
                                                 "manning_raster; relative to the scene file")

    def check(self, path, given):
        # keys that hold other than their default (a validated scene read back writes every default out)
        changed = {f.name for f in dataclasses.fields(self) if "doc" in f.metadata and getattr(self, f.name) != f.default}
        for whole in ("file", "raster"):
            if getattr(self, whole) is not None:
                for name in sorted({"file", "z_outlet", "point_bar"} - {whole} & changed):
                    raise SceneError(join(path, name), getattr(self, name),
                                     f"cannot be combined with bed.{whole} (it holds the whole bed)")
        roughness = sorted({"manning", "manning_file", "manning_raster"} & changed)
        if len(roughness) > 1:
            raise SceneError(join(path, roughness[1]), getattr(self, roughness[1]),
                             f"give one of bed.manning, bed.manning_file, bed.manning_raster; given "
                             f"{', '.join(roughness)}")


@dataclass(frozen=True, kw_only=True)
class FlowConfig:
    order: int = key(PRESET_DEFAULT["flow"]["order"],
                     doc="accuracy: 1 = first order (Euler), 2 = second order in space and time (SSP-RK2, limited)",
                     choices=(1, 2))
    courant: float = key(PRESET_DEFAULT["flow"]["courant"], doc="Courant number of the CFL time step", gt=0, le=1)
    limiter: str = key("minmod", doc="slope limiter of the second-order reconstruction",
                       choices=tuple(m.value for m in Limiter))
    h_dry: float = key(1e-6, doc="depth below which a cell counts as dry", unit="m", gt=0, le=0.1)
    turbulence: str = key("none", doc="depth-averaged Reynolds stresses", choices=tuple(m.value for m in Turbulence))
    max_halvings: int = key(4, doc="a step whose Courant number exceeds 1 (the flow sped up within it) is redone "
                                   "in 2, 4, ... up to 2^max_halvings steps, and the run says so; 0 = stop the run",
                            ge=0, le=20)


@dataclass(frozen=True, kw_only=True)
class BoundaryConfig:
    KINDS: ClassVar = {  # the keys each kind takes
        BoundaryKind.WALL.value: {},
        BoundaryKind.INFLOW_DISCHARGE.value: {"discharge": None, "hydrograph": None, "stage": None},
        BoundaryKind.STAGE.value: {"stage": None, "hydrograph": None},
        BoundaryKind.FREE.value: {},
        BoundaryKind.NORMAL_DEPTH.value: {"slope": None},
    }
    kind: str = key("wall", doc="boundary condition of this side", choices=tuple(KINDS))
    discharge: float | None = key(None, doc="inflow_discharge: constant discharge Q", unit="m3/s", ge=0, le=1e6)
    hydrograph: tuple[tuple[float, float], ...] | None = key(
        None, doc="inflow_discharge: table [[t, Q], ...] (t in s rising, Q in m3/s >= 0); stage: table [[t, stage], "
                  "...] (stage in m); linear in between, held constant outside", min_items=1)
    stage: float | None = key(None, doc="stage: water-surface elevation held at the boundary face while the outflow "
                                        "there is subcritical (a supercritical outflow leaves freely); "
                                        "inflow_discharge: the level of a supercritical inflow (imposed where the "
                                        "inflow at that depth is supercritical; without it the inside depth)",
                              unit="m", ge=-1e4, le=1e4)
    slope: float | None = key(None, doc="normal_depth: energy slope of the outflow (default: bed.slope)", gt=0, le=0.5)

    def check(self, path, given):
        if self.kind == "stage" and (self.stage is None) == (self.hydrograph is None):
            raise SceneError(join(path, "stage"), self.stage, "stage needs exactly one of stage or hydrograph")
        if self.kind != "inflow_discharge":
            return
        if (self.discharge is None) == (self.hydrograph is None):
            raise SceneError(join(path, "discharge"), self.discharge,
                             "inflow_discharge needs exactly one of discharge or hydrograph")
        if self.hydrograph is not None:
            times = [t for t, _ in self.hydrograph]
            for k, (t, q) in enumerate(self.hydrograph):
                at = f"{join(path, 'hydrograph')}[{k + 1}]"
                if q < 0:
                    raise SceneError(at, [t, q], "negative discharge; allowed Q >= 0 [m3/s] (inflow only)")
                if t < 0:
                    raise SceneError(at, [t, q], "negative time; allowed t >= 0 [s]")
                if k and not t > times[k - 1]:
                    raise SceneError(at, [t, q], f"times must rise strictly (previous t = {times[k - 1]:g} s)")

    def discharge_at(self, t: float) -> float:
        """Inflow discharge [m3/s] at time t (constant or interpolated in the hydrograph)."""
        if self.hydrograph is None:
            return float(self.discharge or 0.0)
        import numpy as np
        ts, qs = zip(*self.hydrograph)
        return float(np.interp(t, ts, qs))


@dataclass(frozen=True, kw_only=True)
class BoundariesConfig:
    xi_min: BoundaryConfig = key(BoundaryConfig(), doc="inlet section (i = 0)")
    xi_max: BoundaryConfig = key(BoundaryConfig(), doc="outlet section (i = ni)")
    eta_min: BoundaryConfig = key(BoundaryConfig(), doc="right bank looking downstream (j = 0)")
    eta_max: BoundaryConfig = key(BoundaryConfig(), doc="left bank looking downstream (j = nj)")

    def side(self, name: str) -> BoundaryConfig:
        return getattr(self, name)

    def inflow_discharge(self, t: float = 0.0) -> float:
        """Total inflow discharge [m3/s] over all inflow sides at time t."""
        return sum(self.side(s).discharge_at(t) for s in SIDES if self.side(s).kind == BoundaryKind.INFLOW_DISCHARGE)


@dataclass(frozen=True, kw_only=True)
class InitialConfig:
    KINDS: ClassVar = {"dry": {}, "still": {"level": REQUIRED}, "uniform": {"discharge": None},
                       "file": {"file": REQUIRED}}
    kind: str = key("dry", doc="initial flow state", choices=tuple(KINDS))
    level: float | None = key(None, doc="still: water-surface elevation (dry where the bed is higher)", unit="m",
                              ge=-1e4, le=1e4)
    discharge: float | None = key(None, doc="uniform: discharge of the normal-depth flow in every section "
                                            "(default: the inflow discharge at t = 0)", unit="m3/s", ge=0, le=1e6)
    file: str | None = key(None, doc="file: .npz/.h5 arrays h, u, v of shape (ni, nj); relative to the scene file")


@dataclass(frozen=True, kw_only=True)
class PierConfig:
    KIND_KEY: ClassVar = "shape"
    KINDS: ClassVar = {"circle": {"diameter": REQUIRED},
                       "rectangle": {"length": REQUIRED, "width": REQUIRED, "angle_deg": 0.0, "heading_deg": None}}
    shape: str = key(doc="plan shape of the pier", choices=tuple(KINDS))
    s: float | None = key(None, doc="position: centreline distance from the inlet (with eta)", unit="m", ge=0)
    eta: float | None = key(None, doc="position: fraction across, 0 at eta_min to 1 at eta_max (with s)", ge=0, le=1)
    x: float | None = key(None, doc="position: x of the centre (with y; instead of s, eta)", unit="m")
    y: float | None = key(None, doc="position: y of the centre (with x)", unit="m")
    diameter: float | None = key(None, doc="circle: diameter", unit="m", gt=0, le=1e3)
    length: float | None = key(None, doc="rectangle: side along the flow direction (at angle_deg = 0)", unit="m",
                               gt=0, le=1e3)
    width: float | None = key(None, doc="rectangle: side across the flow (at angle_deg = 0)", unit="m", gt=0, le=1e3)
    angle_deg: float | None = key(None, doc="rectangle: turn of the long side from the local downstream direction, "
                                            "anticlockwise", unit="deg", ge=-180, le=180)
    heading_deg: float | None = key(None, doc="rectangle: direction of the long side on the map, from +x (east) "
                                              "anticlockwise, instead of angle_deg", unit="deg", ge=-360, le=360)
    C_D: float = key(1.0, doc="drag coefficient C_Db of Eq. 17", gt=0, le=10)

    def check(self, path, given):
        if {"angle_deg", "heading_deg"} <= given:
            raise SceneError(join(path, "heading_deg"), self.heading_deg, "give angle_deg (from the channel) or "
                                                                          "heading_deg (on the map), not both")
        along = {"s", "eta"} & given
        xy = {"x", "y"} & given
        if along and xy:
            raise SceneError(join(path, sorted(xy)[0]), None, "give the position as s, eta or as x, y, not both")
        if along != {"s", "eta"} and xy != {"x", "y"}:
            missing = sorted(({"s", "eta"} - along) if along else ({"x", "y"} - xy) if xy else {"s", "eta"})
            raise SceneError(join(path, missing[0]), None, "required: a pier needs its position (s and eta, or x and y)")

    @property
    def half_extent(self) -> float:
        """Radius of the circle that holds the pier [m]."""
        if self.shape == "circle":
            return 0.5 * self.diameter
        return 0.5 * (self.length ** 2 + self.width ** 2) ** 0.5

    def frontal_width(self, flow_angle_rad: float = 0.0) -> float:
        """Width D the pier opposes to flow turned ``flow_angle_rad`` from the local downstream direction [m]."""
        if self.shape == "circle":
            return self.diameter
        import math
        a = math.radians(self.angle_deg) - flow_angle_rad
        return abs(self.length * math.sin(a)) + abs(self.width * math.cos(a))


@dataclass(frozen=True, kw_only=True)
class ForestConfig:
    ALONG: ClassVar = ("s_start", "s_end", "eta_from", "eta_to")
    s_start: float | None = key(None, doc="centreline distance where the patch starts (with s_end, eta_from, eta_to)",
                                unit="m", ge=0)
    s_end: float | None = key(None, doc="centreline distance where the patch ends", unit="m", gt=0)
    eta_from: float | None = key(None, doc="fraction across where the patch starts (0 = eta_min bank)", ge=0, le=1)
    eta_to: float | None = key(None, doc="fraction across where the patch ends", ge=0, le=1)
    polygon: tuple[tuple[float, float], ...] | None = key(
        None, doc="the patch as a polygon [[x, y], ...] (map coordinates where the scene names a CRS), instead of "
                  "s_start, s_end, eta_from, eta_to", unit="m", min_items=3)
    diameter: float = key(doc="trunk diameter", unit="m", gt=0, le=10)
    spacing: float = key(doc="distance between trunks on a square lattice (lambda = diameter / spacing^2)",
                         unit="m", gt=0, le=1e3)
    C_D: float = key(1.0, doc="drag coefficient C_Dv of Eq. 17", gt=0, le=10)

    def check(self, path, given):
        along = [name for name in self.ALONG if name in given]
        if self.polygon is not None and along:
            raise SceneError(join(path, along[0]), getattr(self, along[0]),
                             "give the patch as s_start, s_end, eta_from, eta_to or as a polygon, not both")
        if self.polygon is None:
            missing = [name for name in self.ALONG if name not in given]
            if missing:
                raise SceneError(join(path, missing[0]), None, "required: a patch needs s_start, s_end, eta_from "
                                                               "and eta_to, or a polygon")
            if not self.s_end > self.s_start:
                raise SceneError(join(path, "s_end"), self.s_end, f"must exceed s_start = {self.s_start:g} m")
            if not self.eta_to > self.eta_from:
                raise SceneError(join(path, "eta_to"), self.eta_to, f"must exceed eta_from = {self.eta_from:g}")
        if not self.spacing > self.diameter:
            raise SceneError(join(path, "spacing"), self.spacing,
                             f"trunks overlap; allowed spacing > diameter = {self.diameter:g} m")

    @property
    def density(self) -> float:
        """Frontal area of the trunks per unit volume, lambda = d / spacing^2 [1/m] (Eq. 17)."""
        return self.diameter / self.spacing ** 2


@dataclass(frozen=True, kw_only=True)
class StructuresConfig:
    piers: str | None = key(None, doc="bridge piers in a vector file (GeoJSON, or a shapefile with the extra gis) in "
                                      "crs.epsg, after the [[pier]] tables: Point features with a [[pier]] table's "
                                      "keys as properties (shape, diameter or length, width, heading_deg or "
                                      "angle_deg, C_D), or rectangles drawn as 4-corner Polygons (shape, size and "
                                      "heading from the corners; C_D); relative to the scene file")
    forest: str | None = key(None, doc="tree patches in a vector file (GeoJSON, or a shapefile with the extra gis) in "
                                       "crs.epsg, after the [[forest]] tables: Polygon or MultiPolygon features "
                                       "(no holes) with properties diameter, spacing and C_D as in [[forest]]; "
                                       "relative to the scene file")


@dataclass(frozen=True, kw_only=True)
class ReleaseConfig:
    seed: int = key(0, doc="seed of the random release positions and angles", ge=0, le=2**63 - 1)
    s_start: float = key(doc="release region: start, centreline distance from the inlet", unit="m", ge=0)
    s_end: float = key(doc="release region: end", unit="m", gt=0)
    eta_from: float = key(0.0, doc="release region: fraction across where it starts", ge=0, le=1)
    eta_to: float = key(1.0, doc="release region: fraction across where it ends", ge=0, le=1)
    start: float = key(0.0, doc="time the release begins: the first log enters then (with rate or volume_rate: once "
                                "it has been supplied)", unit="s", ge=0)
    interval: float = key(0.0, doc="time between successive logs entering the water: log k enters at start + k "
                                   "interval, where it was placed, once no log in the water lies over that place "
                                   "(0 = all at start, as a cluster)", unit="s", ge=0, le=1e5)
    heading_spread_deg: float = key(180.0, doc="the logs' headings at release are drawn uniformly within +-half of "
                                               "this of the local downstream direction (180: any heading; 0: "
                                               "along the flow)", unit="deg", ge=0, le=180)
    places: str = key("distinct", doc="where the logs are placed: 'distinct', every log clear of every other; "
                                      "'reused', a log clear only of those entering with it, so that a later log "
                                      "may be placed where an earlier one was (it enters once that one has gone): "
                                      "a supply over time of more logs than the region holds at once",
                      choices=("distinct", "reused"))
    rate: tuple[tuple[float, float], ...] | None = key(
        None, doc="supply hydrograph instead of interval: table [[t, logs per second], ...], t from start (the first "
                  "row at t = 0, then rising), rate >= 0, linear in between, the last rate held after the last row; "
                  "log k enters once k + 1 logs have been supplied, where it was placed, once no log in the water "
                  "lies over that place", min_items=1)
    volume_rate: tuple[tuple[float, float], ...] | None = key(
        None, doc="wood supply hydrograph instead of interval or rate: table [[t, m3 of wood per second], ...], read "
                  "as rate is; log k enters once the wood supplied reaches the volume of logs 0..k (each a cylinder "
                  "of its length and diameter)", min_items=1)

    @property
    def supply(self) -> tuple[str, tuple] | None:
        """("rate" or "volume_rate", its table), or None: logs at start + k interval."""
        for name in ("rate", "volume_rate"):
            if getattr(self, name) is not None:
                return name, getattr(self, name)
        return None

    def check(self, path, given):
        if not self.s_end > self.s_start:
            raise SceneError(join(path, "s_end"), self.s_end, f"must exceed s_start = {self.s_start:g} m")
        if not self.eta_to > self.eta_from:
            raise SceneError(join(path, "eta_to"), self.eta_to, f"must exceed eta_from = {self.eta_from:g}")
        if self.rate is not None and self.volume_rate is not None:
            raise SceneError(join(path, "volume_rate"), None, "give rate or volume_rate, not both")
        if self.supply is None:
            return
        name, table = self.supply
        if self.interval > 0:
            raise SceneError(join(path, "interval"), self.interval, f"give interval or {name}, not both")
        unit = "logs per second" if name == "rate" else "m3 per second"
        for k, (t, r) in enumerate(table):
            at = f"{join(path, name)}[{k + 1}]"
            if k == 0 and t != 0:
                raise SceneError(at, [t, r], "the first row must be at t = 0 (logs.release.start)")
            if k and not t > table[k - 1][0]:
                raise SceneError(at, [t, r], f"times must rise strictly (previous t = {table[k - 1][0]:g} s)")
            if r < 0:
                raise SceneError(at, [t, r], f"negative rate; allowed {unit} >= 0")


@dataclass(frozen=True, kw_only=True)
class SizeDistributionConfig:
    """A distribution of the logs' lengths or diameters ([logs.length_distribution],
    [logs.diameter_distribution]); each is drawn with the release seed, on a stream of its own."""
    KINDS: ClassVar = {"uniform": {"low": REQUIRED, "high": REQUIRED},
                       "normal": {"mean": REQUIRED, "std": REQUIRED, "min": REQUIRED, "max": REQUIRED},
                       "lognormal": {"mean": REQUIRED, "std": REQUIRED, "min": REQUIRED, "max": REQUIRED}}
    kind: str = key(doc="the distribution, drawn with the release seed (normal and lognormal truncated to [min, max] "
                        "by drawing again)", choices=tuple(KINDS))
    low: float | None = key(None, doc="uniform: least value", unit="m", gt=0, le=1e3)
    high: float | None = key(None, doc="uniform: greatest value", unit="m", gt=0, le=1e3)
    mean: float | None = key(None, doc="normal, lognormal: mean (before truncation)", unit="m", gt=0, le=1e3)
    std: float | None = key(None, doc="normal, lognormal: standard deviation (before truncation)", unit="m", gt=0,
                            le=1e3)
    min: float | None = key(None, doc="normal, lognormal: least value (smaller draws are drawn again)", unit="m", gt=0,
                            le=1e3)
    max: float | None = key(None, doc="normal, lognormal: greatest value (larger draws are drawn again)", unit="m",
                            gt=0, le=1e3)

    def check(self, path, given):
        if self.kind == "uniform":
            if not self.high > self.low:
                raise SceneError(join(path, "high"), self.high, f"must exceed low = {self.low:g} m")
            return
        if not self.max > self.min:
            raise SceneError(join(path, "max"), self.max, f"must exceed min = {self.min:g} m")
        if self.kept_fraction < MIN_KEPT_FRACTION:
            raise SceneError(join(path, "min"), self.min, f"[min, max] holds {self.kept_fraction:.2g} of the "
                                                          f"distribution; allowed at least {MIN_KEPT_FRACTION:g}")

    @property
    def bounds(self) -> tuple[float, float]:
        """The least and greatest value it can give [m]."""
        return (self.low, self.high) if self.kind == "uniform" else (self.min, self.max)

    @property
    def log_parameters(self) -> tuple[float, float]:
        """lognormal: (mu, sigma) of the logarithm of the value, from the mean and std of the value."""
        sigma2 = math.log1p((self.std / self.mean) ** 2)
        return math.log(self.mean) - 0.5 * sigma2, math.sqrt(sigma2)

    @property
    def kept_fraction(self) -> float:
        """normal, lognormal: the probability of a draw in [min, max]."""
        def cdf(x):
            if self.kind == "normal":
                return 0.5 * math.erfc(-(x - self.mean) / (self.std * math.sqrt(2.0)))
            mu, sigma = self.log_parameters
            return 0.5 * math.erfc(-(math.log(x) - mu) / (sigma * math.sqrt(2.0)))
        return cdf(self.max) - cdf(self.min)


@dataclass(frozen=True, kw_only=True)
class CaughtConfig:
    rest_speed: float = key(0.1, doc="a log rests once its centroid speed has stayed below this for rest_time "
                                     "(analysis/accumulation.py); scale it with the logs (Froude: x sqrt(d / 0.2 m))",
                            unit="m/s", gt=0, le=100)
    rest_time: float = key(10.0, doc="how long a log stays below rest_speed before it rests (Froude: x sqrt(d / "
                                     "0.2 m))", unit="s", ge=0, le=1e6)
    touch_gap: float = key(0.05, doc="a resting log that no contact force connects is caught by what lies within this "
                                     "gap of its surface: a catcher, or a caught resting log (Froude: x d / 0.2 m)",
                           unit="m", ge=0, le=100)


@dataclass(frozen=True, kw_only=True)
class LogsConfig:
    count: int = key(doc="number of logs", ge=0, le=1_000_000)
    lengths: tuple[float, ...] | None = key(None, doc="log lengths, assigned in turn (log k gets lengths[k mod len]); "
                                                      "or length_distribution", unit="m", gt=0, le=1e3, min_items=1)
    length_distribution: SizeDistributionConfig | None = key(
        None, doc="log lengths drawn from a distribution instead of lengths ([logs.length_distribution])")
    diameter: float | None = key(None, doc=f"log (element) diameter d (default: {LOG_DIAMETER_DEFAULT:g} m, or "
                                           f"diameter_distribution)", unit="m", gt=0, le=MAX_DIAMETER)
    diameter_distribution: SizeDistributionConfig | None = key(
        None, doc="log diameters drawn from a distribution instead of one diameter ([logs.diameter_distribution]); "
                  "each log's elements are then one of its own diameters apart")
    density: float = key(830.0, doc="wood density sigma", unit="kg/m3", gt=0, le=2000)
    element_spacing: float | None = key(None, doc="distance between element centres along a log (default: diameter; "
                                                  "with diameter_distribution: each log's own)", unit="m", gt=0,
                                        le=MAX_DIAMETER)
    root_wad_diameter: float = key(0.0, doc="diameter of a larger element at the upstream end; 0 = none", unit="m",
                                   ge=0, le=20)
    C_D: float = key(1.0, doc="drag coefficient of an element (Eq. 1)", gt=0, le=10)
    C_M: float = key(0.5, doc="added-mass coefficient (Eq. 1)", ge=0, le=5)
    release: ReleaseConfig = key(doc="where and when logs enter ([logs.release])")
    caught: CaughtConfig = key(CaughtConfig(), doc="when a log counts as caught: the thresholds of the accumulation "
                                                   "ratio ([logs.caught])")

    def check(self, path, given):
        if self.diameter_distribution is not None:
            drawn = self.diameter_distribution
            if self.diameter is not None:
                raise SceneError(join(path, "diameter"), self.diameter, "give diameter or diameter_distribution, "
                                                                        "not both")
            if self.element_spacing is not None:
                raise SceneError(join(path, "element_spacing"), self.element_spacing,
                                 "with diameter_distribution each log's elements are one of its diameters apart; "
                                 "leave element_spacing out")
            name = "high" if drawn.kind == "uniform" else "max"
            if drawn.bounds[1] > MAX_DIAMETER:
                raise SceneError(join(path, f"diameter_distribution.{name}"), drawn.bounds[1],
                                 f"out of range; allowed diameter <= {MAX_DIAMETER:g} m")
            thickest, where = drawn.bounds[1], f"the greatest diameter = {drawn.bounds[1]:g} m"
        else:
            diameter = LOG_DIAMETER_DEFAULT if self.diameter is None else self.diameter
            spacing = self.element_spacing if self.element_spacing is not None else diameter
            if spacing > diameter:
                raise SceneError(join(path, "element_spacing"), spacing,
                                 f"elements would leave gaps that logs pass through; allowed element_spacing <= "
                                 f"diameter = {diameter:g} m")
            thickest, where = diameter, f"diameter = {diameter:g} m"
        if self.root_wad_diameter and self.root_wad_diameter < thickest:
            raise SceneError(join(path, "root_wad_diameter"), self.root_wad_diameter,
                             f"allowed 0 (none) or root_wad_diameter >= {where}")
        if (self.lengths is None) == (self.length_distribution is None):
            raise SceneError(join(path, "lengths"), self.lengths, "give the logs' lengths or length_distribution "
                                                                  "(exactly one)")
        if self.length_distribution is not None:
            low = self.length_distribution.bounds[0]
            name = "low" if self.length_distribution.kind == "uniform" else "min"
            if low < thickest:
                raise SceneError(join(path, f"length_distribution.{name}"), low,
                                 f"shorter than the diameter; allowed length >= {where}")
        for k, length in enumerate(self.lengths or ()):
            if length < thickest:
                raise SceneError(f"{join(path, 'lengths')}[{k + 1}]", length,
                                 f"shorter than the diameter; allowed length >= {where}")
        rate = self.release.rate
        if rate is not None and rate[-1][1] == 0:
            supplied = sum(0.5 * (r0 + r1) * (t1 - t0) for (t0, r0), (t1, r1) in zip(rate, rate[1:]))
            if supplied < self.count:
                raise SceneError(join(path, "release.rate"), None, f"supplies {supplied:g} logs and then none; "
                                                                   f"logs.count = {self.count} needs more")
        if self.diameter is None and self.diameter_distribution is None:
            return dataclasses.replace(self, diameter=LOG_DIAMETER_DEFAULT)
        return None


@dataclass(frozen=True, kw_only=True)
class DemConfig:
    dt: float = key(PRESET_DEFAULT["dem"]["dt"], doc="DEM time step; the scene check also refuses one above the "
                              "stable step of a jam for the contacts and the lightest element (docs/logs.md, Time step)",
                    unit="s", gt=0, le=0.1)
    k_n: float = key(PRESET_DEFAULT["dem"]["k_n"], doc="normal contact spring stiffness (Eq. 4; the paper's 5e5 N/m: "
                                                      "preset paper)", unit="N/m", gt=0, le=1e12)
    k_s: float = key(PRESET_DEFAULT["dem"]["k_s"], doc="tangential contact spring stiffness", unit="N/m", ge=0, le=1e12)
    eta_n: float = key(PRESET_DEFAULT["dem"]["eta_n"], doc="normal dashpot coefficient", unit="N s/m", ge=0, le=1e12)
    eta_s: float = key(PRESET_DEFAULT["dem"]["eta_s"], doc="tangential dashpot coefficient", unit="N s/m", ge=0,
                       le=1e12)
    mu: float = key(0.5, doc="Coulomb limit of the tangential spring, |e_s| <= mu e_n", ge=0, le=10)
    overlap_limit: float = key(1.0, doc="the run stops when two bodies overlap by more than this many element "
                                        "diameters (of the thinnest log; the contacts have failed: a log can pass "
                                        "through another or a trunk)", gt=0, le=100)
    substeps: int | str = key(PRESET_DEFAULT["dem"]["substeps"],
                              doc="cap on the DEM steps per coupled flow step: a count N caps the flow step at N dem.dt "
                                  f"(below the flow's CFL step); 'auto': {AUTO_MAX_SUBSTEPS}",
                                allowed="'auto' or 1 <= substeps <= 100000")
    multirate: bool = key(PRESET_DEFAULT["dem"]["multirate"], doc="multi-rate stepping: a log that can reach no other log, obstacle or bank within "
                                     "the coupled flow step drifts over it as one rigid body, its drag integrated "
                                     "exactly, instead of taking the DEM steps (docs/logs.md, Multi-rate stepping)")
    multirate_margin: float = key(1.0, doc="multi-rate safety margin: the reach of a flow step is (1 + margin) x its "
                                           "length x the fastest element or flow at an element; a log drifts when "
                                           "nothing lies within it", ge=0, le=100)

    def check(self, path, given):
        if isinstance(self.substeps, str) and self.substeps != AUTO:
            raise SceneError(join(path, "substeps"), self.substeps, "allowed 'auto' or an integer 1 <= substeps <= 100000")
        if isinstance(self.substeps, int) and not 1 <= self.substeps <= 100000:
            raise SceneError(join(path, "substeps"), self.substeps, "allowed 'auto' or an integer 1 <= substeps <= 100000")


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    duration: float = key(doc="simulated time to run (the CLI's --duration overrides it)", unit="s", gt=0, le=1e9)


@dataclass(frozen=True, kw_only=True)
class OutputConfig:
    snapshot_interval: float | None = key(None, doc="time between snapshots of the fields (default: run.duration / 10); "
                                                    "the first is at t = 0", unit="s", gt=0)
    fields: tuple[str, ...] = key(SNAPSHOT_FIELDS, doc="fields in each snapshot", choices=SNAPSHOT_FIELDS, min_items=1)
    diagnostics_interval: float | None = key(None, doc="time between diagnostics rows (default: snapshot_interval)",
                                             unit="s", gt=0)
    checkpoint_interval: float | None = key(None, doc="simulated time between checkpoints OUT/<name>.checkpoint.h5 "
                                                      "(each replaces the last; default: snapshot_interval); 0 = none. "
                                                      "Ctrl-C also writes one", unit="s", ge=0)

    def check(self, path, given):
        if len(set(self.fields)) != len(self.fields):
            raise SceneError(join(path, "fields"), self.fields, "lists a field twice")
