"""The contact law (MODEL.md Eq. 4) and the drag on an element (Eq. 1) as pointwise functions.

Conventions, for a contact of element i with a partner (another element or a fixed obstacle):
``normal`` is the unit vector from i towards the partner, ``tangent`` = z x normal. ``du`` is the
velocity of i relative to the partner at the contact point, in (normal, tangential) components: a
positive normal component closes the contact. The contact point lies in the middle of the overlap,
at ``r_i - overlap/2`` from i's centre (d/2 of Eq. 3 to first order; with it the torques of a pair
cancel exactly). The force on i is ``-(f_n normal + f_s tangent)``, equal and opposite on the
partner, and its torque about i's centre is ``-(r_i - overlap/2) f_s`` (Eq. 3).
"""

import taichi as ti

from .shapes import A2


@ti.func
def perpendicular(v):
    """z x v: the vector v turned a quarter turn anticlockwise."""
    return ti.Vector([-v[1], v[0]])


@ti.func
def cross(a, b):
    """z-component of a x b for two horizontal vectors."""
    return a[0] * b[1] - a[1] * b[0]


@ti.func
def spring_dashpot(overlap, spring_s, du, stiffness, damping, mu, dt, no_tension: ti.template()):
    """Eq. 4: springs plus dashpots, normal and tangential, with a Coulomb limit.

    ``overlap`` > 0 [m], ``spring_s`` = e_s before the step, ``du`` = (du_n, du_s), ``stiffness`` =
    (k_n, k_s), ``damping`` = (eta_n, eta_s). The normal spring of the linear law is e_n = k_n
    overlap: Eq. 4's sum of k_n du_n dt from first touch, taken from the geometry so that it keeps
    no history (a state set anew, a restart or logs placed overlapping hold the same force). The
    tangential spring is incremental, e_s <- e_s + k_s du_s dt. Returns (force, spring_s): force =
    (f_n, f_s) and e_s after the step. No tension (Cundall): the normal force does not pull. Coulomb
    (Cundall and Strack 1979): when |f_s| would exceed mu f_n the contact slides, f_s = mu f_n with
    the sign of the trial force, the tangential spring carries it and its dashpot is off.
    """
    spring = ti.Vector([stiffness[0] * overlap, spring_s + stiffness[1] * du[1] * dt])
    force = spring + damping * du
    if ti.static(no_tension):
        force[0] = ti.max(force[0], 0.0)
    limit = mu * ti.max(force[0], 0.0)
    if ti.abs(force[1]) > limit:
        force[1] = ti.math.sign(force[1]) * limit
        spring[1] = force[1]
    return force, spring[1]


@ti.func
def pair_relative_velocity(u_i, w_i, arm_i, u_j, w_j, arm_j, normal):
    """(du_n, du_s): velocity of i's contact point relative to j's, both rigidly attached to their
    elements (centre velocity u, spin w, arm from the centre along +normal for i, -normal for j)."""
    tangent = perpendicular(normal)
    du = (u_i + w_i * arm_i * tangent) - (u_j - w_j * arm_j * tangent)
    return ti.Vector([du.dot(normal), du.dot(tangent)])


@ti.func
def contact_force_on_element(force, normal):
    """The force (f_n, f_s) of Eq. 4 as a vector acting on element i."""
    return -(force[0] * normal + force[1] * perpendicular(normal))


@ti.func
def contact_record(spring_s, overlap, force, normal):
    """What a contact leaves of its step (LogSystem.contact_forces): the tangential spring e_s after
    the step, the overlap, (f_n, f_s) and the unit normal."""
    return ti.Vector([spring_s, overlap, force[0], force[1], normal[0], normal[1]])


@ti.func
def drag_factor(rho_w, C_D, diameter):
    """1/2 rho C_D A2 d^2 of Eq. 1 [kg/m]: the drag is this times |u - u_i| (u - u_i)."""
    return 0.5 * rho_w * C_D * A2 * diameter * diameter


@ti.func
def element_drag(factor, u_flow, u_element):
    """Eq. 1: F_D = 1/2 rho C_D A2 d^2 |u - u_i| (u - u_i), with ``factor`` = 1/2 rho C_D A2 d^2
    (:func:`drag_factor`, scaled by the wetted fraction where grounded)."""
    slip = u_flow - u_element
    return factor * slip.norm() * slip
