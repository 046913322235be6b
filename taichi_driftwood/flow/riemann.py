"""Approximate Riemann solvers for the shallow-water equations, as pure functions of the left and
right states and the unit face normal (nx, ny) pointing from left to right.

Fluxes are returned per unit face length in Cartesian components (mass [m2/s], x- and y-momentum
[m3/s2]): the finite-volume form of MODEL.md Eqs. 11-13 multiplies them by the face length.
"""

import taichi as ti


@ti.func
def physical_flux(h, u, v, nx, ny, g):
    """Flux of (h, hu, hv) through a face of unit normal n: h u_n (1, u, v) + g h^2 / 2 (0, nx, ny)."""
    un = u * nx + v * ny
    pressure = 0.5 * g * h * h
    return ti.Vector([h * un, h * un * u + pressure * nx, h * un * v + pressure * ny])


@ti.func
def wave_speeds(hL, unL, hR, unR, g):
    """Slowest and fastest signal speeds (Toro 2001, Eqs. 10.48-10.49: two-rarefaction estimate of the
    star state, and the exact dry-front speeds u -/+ 2c when one side is dry)."""
    cL = ti.sqrt(g * hL)
    cR = ti.sqrt(g * hR)
    sL = 0.0
    sR = 0.0
    if hL <= 0.0:
        sL = unR - 2.0 * cR
        sR = unR + cR
    elif hR <= 0.0:
        sL = unL - cL
        sR = unL + 2.0 * cL
    else:
        u_star = 0.5 * (unL + unR) + cL - cR
        c_star = 0.5 * (cL + cR) + 0.25 * (unL - unR)
        sL = ti.min(unL - cL, u_star - c_star)
        sR = ti.max(unR + cR, u_star + c_star)
    return sL, sR


@ti.func
def hllc_flux(hL, uL, vL, hR, uR, vR, nx, ny, g):
    """HLLC flux (Toro 2001, section 10.5): HLL for mass and normal momentum, the tangential velocity
    carried across the contact wave of speed s_star. Zero when both sides are dry."""
    flux = ti.Vector([0.0, 0.0, 0.0])
    if hL > 0.0 or hR > 0.0:
        unL = uL * nx + vL * ny
        unR = uR * nx + vR * ny
        utL = -uL * ny + vL * nx
        utR = -uR * ny + vR * nx
        sL, sR = wave_speeds(hL, unL, hR, unR, g)
        FL = ti.Vector([hL * unL, hL * unL * unL + 0.5 * g * hL * hL])
        FR = ti.Vector([hR * unR, hR * unR * unR + 0.5 * g * hR * hR])
        normal = ti.Vector([0.0, 0.0])
        if sL >= 0.0:
            normal = FL
        elif sR <= 0.0:
            normal = FR
        else:
            UL = ti.Vector([hL, hL * unL])
            UR = ti.Vector([hR, hR * unR])
            normal = (sR * FL - sL * FR + sL * sR * (UR - UL)) / (sR - sL)
        s_star = (sL * hR * (unR - sR) - sR * hL * (unL - sL)) / (hR * (unR - sR) - hL * (unL - sL))
        ut = utL if s_star >= 0.0 else utR
        tangential = normal[0] * ut
        flux = ti.Vector([normal[0], normal[1] * nx - tangential * ny, normal[1] * ny + tangential * nx])
    return flux


@ti.func
def wall_flux(h, u, v, nx, ny, g):
    """Flux through a slip wall of outward unit normal n: no mass, and the pressure of the HLL solution
    of the inside state against its mirror image, h u_n^2 + g h^2/2 + (|u_n| + c) h u_n (never < 0)."""
    un = u * nx + v * ny
    pressure = ti.max(0.0, h * un * un + 0.5 * g * h * h + (ti.abs(un) + ti.sqrt(g * h)) * h * un)
    return ti.Vector([0.0, pressure * nx, pressure * ny])
