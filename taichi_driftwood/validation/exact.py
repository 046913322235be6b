"""Exact solutions of the shallow-water equations for validation: pure NumPy/SciPy, no Taichi.

Every function takes physical coordinates [m] and times [s] and returns depths [m] and velocities
[m/s] (or a water level) on the same points. References:

- dam breaks: Stoker (1957) on a wet bed, Ritter (1892) on a dry bed;
- steady flow over a bump: Goutal and Maurel (1997), the SWASHES collection (Delestre et al. 2013);
- Thacker (1981), planar surface oscillating in a paraboloid;
- Manning normal depth; bend superelevation (e.g. Chow 1959, Sec. 15-3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

G = 9.81  # gravity [m/s2]


# --- Lake at rest ----------------------------------------------------------------------------------

def lake_at_rest(z_bed, z_surface: float):
    """Depth of still water at level ``z_surface`` over ``z_bed`` (zero where the bed emerges)."""
    return np.maximum(z_surface - np.asarray(z_bed, dtype=float), 0.0)


# --- Dam breaks ------------------------------------------------------------------------------------

def _rarefaction(xi, c_left: float, g: float):
    """Depth and velocity in the centred rarefaction fan at x/t = xi behind a still column."""
    return (2.0 * c_left - xi) ** 2 / (9.0 * g), 2.0 / 3.0 * (c_left + xi)


def stoker_middle_state(h_left: float, h_right: float, g: float = G) -> tuple[float, float, float]:
    """(h_m, u_m, shock speed) of the wet dam break: the 1-rarefaction (u_m + 2 c_m = 2 c_l) meets the
    2-shock whose Rankine-Hugoniot relation gives u_m = (h_m - h_r) sqrt(g (h_m + h_r) / (2 h_m h_r))."""
    if not h_left > h_right > 0:
        raise ValueError(f"Stoker: need h_left > h_right > 0, got {h_left}, {h_right}")
    c_left = np.sqrt(g * h_left)

    def mismatch(h_m):
        return 2.0 * (c_left - np.sqrt(g * h_m)) - (h_m - h_right) * np.sqrt(
            0.5 * g * (h_m + h_right) / (h_m * h_right))

    h_m = brentq(mismatch, h_right, h_left, xtol=1e-15, rtol=1e-15)
    u_m = 2.0 * (c_left - np.sqrt(g * h_m))
    return h_m, u_m, h_m * u_m / (h_m - h_right)


def stoker(x, t: float, h_left: float, h_right: float, x_dam: float = 0.0, g: float = G):
    """Wet-bed dam break (still water h_left for x < x_dam, h_right > 0 beyond) at time t > 0: (h, u)."""
    h_m, u_m, shock = stoker_middle_state(h_left, h_right, g)
    c_left, c_m = np.sqrt(g * h_left), np.sqrt(g * h_m)
    xi = (np.asarray(x, dtype=float) - x_dam) / t
    h_fan, u_fan = _rarefaction(xi, c_left, g)
    h = np.select([xi <= -c_left, xi <= u_m - c_m, xi <= shock], [h_left, h_fan, h_m], h_right)
    u = np.select([xi <= -c_left, xi <= u_m - c_m, xi <= shock], [0.0, u_fan, u_m], 0.0)
    return h, u


def ritter(x, t: float, h_left: float, x_dam: float = 0.0, g: float = G):
    """Dry-bed dam break (still water h_left for x < x_dam, dry beyond) at time t > 0: (h, u).
    The front runs at 2 sqrt(g h_left)."""
    c_left = np.sqrt(g * h_left)
    xi = (np.asarray(x, dtype=float) - x_dam) / t
    h_fan, u_fan = _rarefaction(xi, c_left, g)
    h = np.select([xi <= -c_left, xi <= 2.0 * c_left], [h_left, h_fan], 0.0)
    u = np.select([xi <= -c_left, xi <= 2.0 * c_left], [0.0, u_fan], 0.0)
    return h, u


# --- Steady flow over a bump (Goutal and Maurel 1997) ------------------------------------------------

@dataclass(frozen=True)
class Bump:
    """A 25 m channel with the bed z = 0.2 - 0.05 (x - 10)^2 on 8 < x < 12 (zero elsewhere)."""

    length: float = 25.0
    crest_x: float = 10.0
    half_width: float = 2.0
    height: float = 0.2

    def bed(self, x):
        x = np.asarray(x, dtype=float)
        curvature = self.height / self.half_width**2  # 0.05 1/m
        return np.where(np.abs(x - self.crest_x) < self.half_width,
                        self.height - curvature * (x - self.crest_x) ** 2, 0.0)


BUMP_CASES = {  # name: (unit discharge q [m2/s], outlet depth h_out [m])
    "subcritical": (4.42, 2.0),
    "transcritical_jump": (0.18, 0.33),
    "transcritical": (1.53, 0.66),
}


def critical_depth(q: float, g: float = G) -> float:
    return (q * q / g) ** (1.0 / 3.0)


def depth_from_head(head, z_bed, q: float, supercritical, g: float = G):
    """Depth with Bernoulli head z_b + h + q^2 / (2 g h^2) = ``head`` on the sub- or supercritical branch.

    Where the head is below the critical one (the flow would choke) the critical depth is returned."""
    h_c = critical_depth(q, g)
    energy = np.broadcast_to(np.asarray(head, dtype=float) - z_bed, np.shape(z_bed))
    branch = np.broadcast_to(supercritical, energy.shape)
    h = np.full(energy.shape, h_c)
    for k in np.ndindex(energy.shape):
        e = energy[k]
        if e > 1.5 * h_c * (1.0 + 1e-14):
            lo, hi = (1e-6 * h_c, h_c) if branch[k] else (h_c, e)
            h[k] = brentq(lambda d: d + q * q / (2.0 * g * d * d) - e, lo, hi, xtol=1e-14, rtol=1e-14)
    return h


def _momentum_function(h, q: float, g: float):
    """Specific force q^2/(g h) + h^2/2 [m2]: conserved across a hydraulic jump."""
    return q * q / (g * h) + 0.5 * h * h


def steady_bump(x, q: float, h_out: float, bump: Bump = Bump(), g: float = G):
    """Steady depth (n,) over the bump for unit discharge q and outlet depth h_out.

    Subcritical if the outlet head passes the crest; otherwise critical at the crest, subcritical
    upstream, supercritical downstream until a hydraulic jump where the momentum function of the
    supercritical branch equals that of the subcritical flow set by the outlet (Rankine-Hugoniot for a
    steady shock). Returns (h, x_jump) with x_jump = None when there is no jump.
    """
    x = np.asarray(x, dtype=float)
    z = bump.bed(x)
    head_out = h_out + q * q / (2.0 * g * h_out**2)
    h_c = critical_depth(q, g)
    if head_out >= bump.height + 1.5 * h_c:
        return depth_from_head(head_out, z, q, False, g), None
    head_up = bump.height + 1.5 * h_c  # critical at the crest
    downstream = x > bump.crest_x
    h_super = depth_from_head(head_up, z, q, downstream, g)

    def momentum_gap(xs):
        zs = bump.bed(xs)
        h1 = depth_from_head(head_up, zs, q, True, g)
        h2 = depth_from_head(head_out, zs, q, False, g)
        return float(_momentum_function(h1, q, g) - _momentum_function(h2, q, g))

    if momentum_gap(bump.length) > 0:  # supercritical flow too strong for the outlet: no jump
        return h_super, None
    # the subcritical branch of the outlet head exists only where z_b < head_out - 1.5 h_c
    room = bump.height - (head_out - 1.5 * h_c)
    x_sub = bump.crest_x + bump.half_width * np.sqrt(min(max(room, 0.0) / bump.height, 1.0))
    x_jump = brentq(momentum_gap, x_sub + 1e-9, bump.length, xtol=1e-12)
    after = x > x_jump
    h_sub_out = depth_from_head(head_out, z, q, False, g)
    return np.where(after, h_sub_out, h_super), x_jump


# --- Uniform flow with Manning friction --------------------------------------------------------------

def normal_depth_wide(q: float, slope: float, manning: float) -> float:
    """Normal depth [m] of a wide channel (hydraulic radius = depth) for unit discharge q [m2/s]:
    q = h^(5/3) S^(1/2) / n. This is the uniform state of the depth-averaged model, whose bed shear
    (MODEL.md Eq. 14) uses the depth, with frictionless (slip) walls."""
    return (manning * q / np.sqrt(slope)) ** 0.6


def normal_depth_rectangular(discharge: float, width: float, slope: float, manning: float) -> float:
    """Normal depth [m] of a rectangular channel of ``width`` [m] with friction on the walls too:
    Q = (1/n) A R^(2/3) S^(1/2), A = B h, R = B h / (B + 2 h)."""
    def mismatch(h):
        area = width * h
        return area * (area / (width + 2.0 * h)) ** (2.0 / 3.0) * np.sqrt(slope) / manning - discharge
    wide = normal_depth_wide(discharge / width, slope, manning)
    return brentq(mismatch, wide, 10.0 * wide + width, xtol=1e-14)


# --- Thacker (1981): planar surface in a paraboloid --------------------------------------------------

@dataclass(frozen=True)
class ThackerPlanar:
    """Bed z = -h0 (1 - r^2/a^2) about ``centre``; the water surface stays a plane tilting round the
    basin with angular frequency omega = sqrt(2 g h0)/a; the shoreline is a circle of radius a whose
    centre moves on a circle of radius ``amplitude`` [m] about ``centre``. Defaults: SWASHES (a = 1 m, h0 = 0.1 m, amplitude 0.5 m, 4 m x 4 m box)."""

    a: float = 1.0
    h0: float = 0.1
    amplitude: float = 0.5
    centre: tuple[float, float] = (2.0, 2.0)
    g: float = G

    @property
    def omega(self) -> float:
        return np.sqrt(2.0 * self.g * self.h0) / self.a

    @property
    def period(self) -> float:
        return 2.0 * np.pi / self.omega

    def bed(self, x, y):
        r2 = (np.asarray(x) - self.centre[0]) ** 2 + (np.asarray(y) - self.centre[1]) ** 2
        return -self.h0 * (1.0 - r2 / self.a**2)

    def state(self, x, y, t: float):
        """(h, u, v) at time t: u = -amplitude omega sin(omega t), v = amplitude omega cos(omega t)
        where wet, zero where dry."""
        X, Y = np.asarray(x) - self.centre[0], np.asarray(y) - self.centre[1]
        wt = self.omega * t
        eta = self.amplitude
        surface = eta * self.h0 / self.a**2 * (2.0 * X * np.cos(wt) + 2.0 * Y * np.sin(wt) - eta)
        h = np.maximum(surface - self.bed(x, y), 0.0)
        wet = h > 0
        return h, np.where(wet, -eta * self.omega * np.sin(wt), 0.0), np.where(wet, eta * self.omega * np.cos(wt), 0.0)

    def volume(self) -> float:
        """Water volume [m3] (constant): h = h0/a^2 (a^2 - |X - shift|^2) is a paraboloid cap of
        radius a about the shifted shoreline centre, so pi h0 a^2 / 2."""
        return 0.5 * np.pi * self.h0 * self.a**2


# --- Bend superelevation -----------------------------------------------------------------------------

def superelevation(mean_velocity: float, width: float, radius: float, g: float = G) -> float:
    """Rise of the water surface from the inner to the outer bank of a bend, U^2 B / (g r) [m]:
    the centripetal acceleration U^2/r balanced by the transverse surface slope g dz_s/dr."""
    return mean_velocity**2 * width / (g * radius)


def free_vortex_superelevation(mean_velocity: float, width: float, radius: float, g: float = G) -> float:
    """The same rise for the irrotational (free-vortex) flow u = C/r of an inviscid bend, with C set by
    the mean velocity over the section: C^2/(2g) (1/r_i^2 - 1/r_o^2). Tends to U^2 B/(g r) as B/r -> 0."""
    r_inner, r_outer = radius - 0.5 * width, radius + 0.5 * width
    c = mean_velocity * width / np.log(r_outer / r_inner)
    return c * c / (2.0 * g) * (1.0 / r_inner**2 - 1.0 / r_outer**2)


# --- Steady flow with Manning friction over a variable bed (MacDonald et al. 1995) -------------------

def friction_slope(q: float, h, manning: float):
    """Manning friction slope of a wide channel, S_f = n^2 q^2 / h^(10/3) (MODEL.md Eq. 14)."""
    return manning * manning * q * q / np.asarray(h, dtype=float) ** (10.0 / 3.0)


@dataclass(frozen=True)
class MacDonald:
    """A steady depth profile h(x) prescribed first, the bed that carries it derived after
    (MacDonald, Baines, Nichols and Samuels 1995; SWASHES, Delestre et al. 2013, Sec. 3.2): from the
    steady momentum balance (1 - Fr^2) dh/dx = -dz_b/dx - S_f,

        z_b(x) = z_b(L) + int_x^L [(1 - q^2 / (g h^3)) h' + S_f] dx',

    integrated by Gauss-Legendre quadrature on a fine partition (1e-14 relative). The depth is exact at
    every point; only the bed carries quadrature error. ``profile``: "subcritical" (Fr 0.54-0.99 by the
    ends), "supercritical" (Fr 1.40 at the middle, 1.01 at the ends) or "transcritical" (subcritical
    inflow, critical at x = L / 2, supercritical outflow); L = 1000 m, q = 2 m2/s."""

    profile: str = "subcritical"
    length: float = 1000.0
    q: float = 2.0
    g: float = G

    @property
    def manning(self) -> float:
        return 0.0218 if self.profile == "transcritical" else 0.033

    @property
    def h_critical(self) -> float:
        return critical_depth(self.q, self.g)

    def depth(self, x):
        """h(x) [m] and dh/dx [-]."""
        s = np.asarray(x, dtype=float) / self.length - 0.5
        hc = (4.0 / self.g) ** (1.0 / 3.0)
        if self.profile == "subcritical":
            bump = np.exp(-16.0 * s * s)
            return hc * (1.0 + 0.5 * bump), hc * 0.5 * bump * (-32.0 * s) / self.length
        if self.profile == "supercritical":
            dip = np.exp(-36.0 * s * s)
            return hc * (1.0 - 0.2 * dip), -hc * 0.2 * dip * (-72.0 * s) / self.length
        if self.profile == "transcritical":
            k = np.where(s <= 0.0, 3.0, 6.0)  # 1 - tanh(3 s) / 3 upstream, 1 - tanh(6 s) / 6 downstream
            t = np.tanh(k * s)
            return hc * (1.0 - t / k), -hc * (1.0 - t * t) / self.length
        raise ValueError(f"MacDonald profile = {self.profile!r}: allowed subcritical, supercritical, transcritical")

    def bed_slope(self, x):
        """-dz_b/dx = (1 - q^2 / (g h^3)) h' + S_f."""
        h, dh = self.depth(x)
        return (1.0 - self.q * self.q / (self.g * h**3)) * dh + friction_slope(self.q, h, self.manning)

    def bed(self, x, z_outlet: float = 0.0, pieces: int = 4000, nodes: int = 8):
        """z_b(x) [m], z_b(L) = z_outlet."""
        x = np.asarray(x, dtype=float)
        edges = np.linspace(0.0, self.length, pieces + 1)
        t, w = np.polynomial.legendre.leggauss(nodes)
        a, b = edges[:-1, None], edges[1:, None]
        drop = np.sum(0.5 * (b - a) * w * self.bed_slope(0.5 * (a + b) + 0.5 * (b - a) * t), axis=1)
        z_edges = z_outlet + np.concatenate([np.cumsum(drop[::-1])[::-1], [0.0]])  # z_b at the edges
        k = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, pieces - 1)
        lo = edges[k]
        # from the edge below x up to x, with the same quadrature on [lo, x]
        part = 0.5 * (x - lo)[..., None] * np.sum(w * self.bed_slope(lo[..., None] + 0.5 * (x - lo)[..., None] * (1 + t)),
                                                  axis=-1, keepdims=True)
        return z_edges[k] - part[..., 0]


# --- Steady flow with Manning friction in a channel of varying width ------------------------------------

@dataclass(frozen=True)
class VaryingWidth:
    """A rectangular channel contracting smoothly, B(x) = B0 (1 - a exp(-((x - L/2) / w)^2)), on a
    uniform bed slope S0 with Manning friction on the bed (slip banks, the depth-averaged model),
    discharge Q. The cross-section-mean depth follows the gradually varied flow equation

        dh/dx = (S0 - S_f + Q^2 B' / (g B^3 h^2)) / (1 - Fr^2),  S_f = n^2 (Q/B)^2 / h^(10/3),
        Fr^2 = Q^2 / (g B^2 h^3),

    integrated upstream from the outlet depth (subcritical) with scipy's solve_ivp (DOP853, rtol 1e-12).
    It neglects the transverse velocity of the 2-D flow, of relative size (B'/2)^2 <= 7e-5 here
    (a depth effect of ~1e-6 m): the floor under which a 2-D computation cannot converge to it."""

    length: float = 1000.0
    width: float = 20.0  # B0 [m]
    contraction: float = 0.2  # a
    half_length: float = 200.0  # w [m]
    slope: float = 1e-3
    manning: float = 0.03
    discharge: float = 20.0  # Q [m3/s]
    g: float = G

    def breadth(self, x):
        """B(x) [m] and dB/dx."""
        r = (np.asarray(x, dtype=float) - 0.5 * self.length) / self.half_length
        bump = self.contraction * np.exp(-r * r)
        return self.width * (1.0 - bump), self.width * bump * 2.0 * r / self.half_length

    @property
    def h_outlet(self) -> float:
        """The outlet depth: the normal depth of the unit discharge at the outlet's width."""
        return normal_depth_wide(self.discharge / self.breadth(self.length)[0], self.slope, self.manning)

    def slope_of_depth(self, x, h):
        b, db = self.breadth(x)
        q = self.discharge / b
        froude2 = q * q / (self.g * h**3)
        return (self.slope - friction_slope(q, h, self.manning) + q * q * db / (self.g * b * h * h)) / (1.0 - froude2)

    def depth(self, x):
        """Cross-section-mean depth h(x) [m] at the points x (any order)."""
        from scipy.integrate import solve_ivp
        x = np.asarray(x, dtype=float)
        points, inverse = np.unique(x, return_inverse=True)  # rising; integrated from the outlet down
        sol = solve_ivp(lambda s, h: self.slope_of_depth(s, h), (self.length, min(0.0, points[0])),
                        [self.h_outlet], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=points[::-1])
        return sol.y[0][::-1][inverse].reshape(x.shape)
