"""The biped's feet in submerged sand in a running model: :class:`SandFeet` applies the
granular resistive force of :mod:`octolib.biped.sand` to the sphere feet each physics step.

**Time stepping: backward Euler in the foot's velocity.** The fade makes the force stiff in
the velocity: below ``v0`` it is a damper ``c ~ G / v0`` (``G`` the unfaded force; 0.17 N
for a standing foot 7 mm deep, so ``c ~ 33`` N s/m, and several times more under the walking
load), acting on a foot whose effective mass across the leg is about 3 g (25-45 g along it,
where the leg's axial damping is taken implicitly by the integrator). ``c dt / m ~ 11`` at
1 ms (an explicit damper reverses the velocity above 1 and grows above 2), so a force from
the velocity at the start of the step reversed the foot's velocity every step; bounded only
by the tanh, the
chatter made the sand walk's speed change by 7-16 % between dt = 1 ms and 0.5 ms.
:meth:`SandFeet.apply` therefore evaluates RFT at the velocity at the *end* of the step (the
positions stay those at its start). After ``mj_step1`` it asks MuJoCo for the step without
sand forces (actuation, smooth acceleration and the constraint forces), giving the feet
centres' free end velocities ``v_free = J (qvel + dt H^-1 (qfrc_smooth + qfrc_constraint))``
and their response to an impulse, ``A = dt J H^-1 J^T`` with ``H = M + dt D`` (``D`` the dofs'
damping, as the implicitfast and Euler integrators take it; fluid-force derivatives are
left out), and solves

    u = V(F_rft(u))       (both feet together when both are in the sand)

for the end velocities ``u``, where ``V(F)`` is the step MuJoCo will take with the sand's
forces and torques in ``xfrc_applied``: its acceleration and constraint stages are run for
each trial force (:meth:`SandFeet._end_velocity`), so the floor's contact force responds to
the sand's force as it will in ``mj_step2``. (The first version held the constraint forces
at their sand-free value, ``V(F) = v_free + A F``. Once a foot had sunk through the layer
onto the tank bottom, that solved for a velocity of about 1 mm/s which the contact then
stopped, so the force was that of a velocity the foot never had, an error that did not
shrink with the step: the sand walk lost 0.04-0.07 cm/s (11-28 %) of its speed per halving
of the step down to 0.0156 ms. ``SandFeet(constraint_aware=False)`` keeps that solve to show it.) The Newton
Jacobian is ``I - A_c C`` with ``A_c`` the feet's mobility with the active constraint rows
responding as quadratic ones (:meth:`SandFeet._constrained_mobility`); the solve is damped
Newton (finite-difference Jacobian with a step
relative to ``min(|u|, v0)``, halving the step until the residual drops; the first guess is a
Newton step from the last step's solution with its force and Jacobian, which alone meets the
tolerance in about 2 of 3 walking steps). The tolerance, ``NEWTON_TOL`` v0 = 50 um/s on the
velocity, bounds the force's error by about 1 % of the unfaded force. Where the force is
still not smooth in ``u`` (presumably a velocity turning through the vertical, where the
elements' planes turn with it) Newton stops at its cap or when halving no longer helps, with
the best iterate (in a 2-cycle walk at 1 ms: residual below 0.01 v0 in 90 % of the steps,
below 0.04 v0 in 99 %, at most 0.2 v0). ``H^-1`` comes from MuJoCo's sparse factorisation of
``M`` with ``dt D`` added to its diagonal (``A`` and ``J H^-1 q`` from its half solve), ``M``
and mj_step1's factor put back before ``mj_step2``. Each force evaluation takes every element
of the wet feet, at ``u`` and at its three probes, in one vectorised call
(:func:`_rft_grid`: the law of :func:`octolib.biped.sand.element_forces` with the smooth leading share, in
fewer numpy calls; tests hold it to the per-element path within 1e-12). The force and torque
applied are those of the elements at ``u`` (the torque is the elements' own, not rescaled;
the foot's spin is taken at the start of the step). As
dt -> 0, ``A -> 0`` and this is the explicit force (first order in dt); at any dt a foot
the sand can stop within the step ends it at a small velocity of its own sign instead of
reversing (tests: a 3 g ball at dt = 5 ms .. 1 s). ``SandFeet(implicit=False)`` keeps the
explicit force for comparison.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.linalg import lapack

from octolib.biped.sand import (
    A,
    B,
    C,
    D,
    SandMedium,
    element_cap_sin,
    sphere_elements,
    sphere_force,
)

FD_STEP = 0.02  # finite-difference step of the Newton Jacobian, in units of v0
NEWTON_TOL = 1e-2  # velocity residual of the implicit solve, in units of v0
NEWTON_MAX_ITER = 16
NEWTON_HALVINGS = 6

_ROLL1, _ROLL2 = np.array([1, 2, 0]), np.array([2, 0, 1])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (shape (..., 3)); ``np.cross`` costs more for small arrays."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a[..., _ROLL1] * b[..., _ROLL2] - a[..., _ROLL2] * b[..., _ROLL1]


# the generic series regrouped for :func:`_rft_grid`: -alpha_x = cg (X1 c2b + X0) + s2b (X2 sg + X3)
# and alpha_z = Z0 + Z1 c2b + Z2 s2b cg + sg (Z3 c2b + Z4) (the phases 2 beta +- gamma expanded)
_X1, _X0 = -(C[(1, 1)] + C[(-1, 1)]), -C[(0, 1)]
_X2, _X3 = -(C[(-1, 1)] - C[(1, 1)]), -D[(1, 0)]
_Z0, _Z1 = A[(0, 0)], A[(1, 0)]
_Z2, _Z3, _Z4 = B[(1, 1)] - B[(-1, 1)], B[(1, 1)] + B[(-1, 1)], B[(0, 1)]


def _rft_grid(
    normal: tuple[np.ndarray, ...], vel: np.ndarray, scale_pi: np.ndarray, v0_m_s: float
) -> np.ndarray:
    """:func:`octolib.biped.sand._rft_rows` with the smooth leading share and the fade, laid out for
    :class:`SandFeet`: ``vel`` (3, P, M) m/s holds P velocity probes of the same M elements;
    ``normal`` = (normals (3, 1, M), n_z, n_z^2, -2 n_z (each (M,)), 1 / cap) with ``cap``
    the :func:`element_cap_sin`; ``scale_pi`` (M,) = zeta depth area / pi (N). Returns the
    forces (3, P, M), N. The same law and arithmetic in about 60 numpy calls instead of
    100 (at these sizes a call's overhead costs more than its arithmetic); resting rows get
    zero through the fade (``v0_m_s`` > 0)."""
    nrm, nz, nz2, nzm2, inv_cap = normal
    vx, vy, vz = vel
    sq = vel * vel
    vh2 = sq[0] + sq[1]
    vh = np.sqrt(vh2)
    speed = np.sqrt(vh2 + sq[2])
    inv_s = 1.0 / np.maximum(speed, 1e-300)
    cg = vh * inv_s  # cos gamma; below 1e-9: moving straight up or down
    nvp = nrm * vel
    nv_h = nvp[0] + nvp[1]
    x = (nv_h + nvp[2]) * (inv_s * inv_cap)  # normal . v_hat / cap
    np.maximum(x, -1.0, out=x)
    np.minimum(x, 1.0, out=x)
    lead = np.arcsin(x) + x * np.sqrt(1.0 - x * x)  # pi (leading share - 1/2)
    if cg.min() <= 1e-9:  # straight up or down: the normal's horizontal part sets the plane
        vertical = cg <= 1e-9
        nx, ny = nrm[0, 0], nrm[1, 0]
        flat = np.hypot(nx, ny) <= 1e-12
        hx = np.where(vertical, np.where(flat, 1.0, nx), vx)
        hy = np.where(vertical, np.where(flat, 0.0, ny), vy)
        inv_h = 1.0 / np.hypot(hx, hy)
        ex, ey = hx * inv_h, hy * inv_h
        nh = nx * ex + ny * ey
    else:
        inv_h = 1.0 / vh
        ex, ey = vx * inv_h, vy * inv_h
        nh = nv_h * inv_h
    nh2 = nh * nh
    q = nh2 + nz2
    inv_q = 1.0 / np.maximum(q, 1e-300)
    c2b = (nz2 - nh2) * inv_q
    s2b = nh * nzm2 * inv_q
    sg = vz * -inv_s
    mag = scale_pi * (lead + np.pi / 2) * np.sqrt(q) * np.tanh(speed * (1 / v0_m_s))
    out = np.empty_like(vel)
    fh = (cg * (_X1 * c2b + _X0) + s2b * (_X2 * sg + _X3)) * mag  # -alpha_x |F|
    np.multiply(fh, ex, out=out[0])
    np.multiply(fh, ey, out=out[1])
    np.multiply(_Z0 + _Z1 * c2b + _Z2 * s2b * cg + sg * (_Z3 * c2b + _Z4), mag, out=out[2])
    return out


@dataclass(frozen=True)
class _WetSet:
    """Constants of one set of wet feet for :meth:`SandFeet._solve` (k feet, n elements each,
    M = k n): ``rel`` (3, k, n) the elements' centres from the feet's, ``rel_a`` / ``rel_b``
    its components rolled by 1 / 2 (for cross products), ``normal`` the element normals
    for :func:`_rft_grid`, ``zeta_area`` (k, 1) zeta times an element's area / pi (N/m),
    ``eye`` (3 k, 3 k) the identity of the Newton matrix ``I - A C``, ``blocks``
    (k, 1, k, 1) the identity that lays the feet's Jacobians on the diagonal,
    ``radii`` (k,) m, ``spin`` (3 n, 3) the cross-product matrices w -> w x normal."""

    feet: list[int]
    geoms: np.ndarray
    bodies: np.ndarray
    rel: np.ndarray
    rel_a: np.ndarray
    rel_b: np.ndarray
    normal: tuple[np.ndarray, ...]
    zeta_area: np.ndarray
    eye: np.ndarray
    blocks: np.ndarray
    radii: np.ndarray
    spin: np.ndarray


def _gesv(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with M x = b by LAPACK's gesv (as ``np.linalg.solve``, without its overhead)."""
    lu, piv, x, info = lapack.dgesv(M, b)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular Newton matrix in the sand force (gesv info {info})")
    return x


# probe p of the finite-difference Jacobian adds h e_(p-1) to the velocity: _PROBE[c, p]
_PROBE = np.vstack([np.zeros(3), np.eye(3)]).T.copy()


class SandFeet:
    """Applies RFT to sphere feet of a compiled model: :meth:`apply` writes each foot's force
    and torque into ``data.xfrc_applied`` of its body (at the body's centre of mass).

    ``implicit`` (default) solves for the force at the end-of-step velocity (backward Euler,
    see the module docstring); ``implicit=False`` is the explicit force from the velocity at
    the start of the step (kept to show the difference; it does not converge in ``dt``).
    ``constraint_aware`` (default) solves with the floor's contact force responding to the
    sand's; ``False`` holds it at its sand-free value (the first version, kept to show the
    error it makes once a foot rests on the tank bottom)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        foot_geoms: list[int],
        surface_z_m: float,
        medium: SandMedium,
        n: int = 48,
        implicit: bool = True,
        constraint_aware: bool = True,
    ):
        self.model, self.geoms = model, [int(g) for g in foot_geoms]
        self.bodies = [int(model.geom_bodyid[g]) for g in self.geoms]
        self.radii = [float(model.geom_size[g, 0]) for g in self.geoms]
        self.surface_z_m, self.medium, self.n = float(surface_z_m), medium, n
        self.implicit = bool(implicit)
        self.constraint_aware = bool(constraint_aware)
        if self.implicit and model.opt.integrator not in (
            mujoco.mjtIntegrator.mjINT_EULER,
            mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        ):
            raise ValueError(
                f"integrator {model.opt.integrator}: the implicit sand force "
                "models Euler or implicitfast (damping implicit, M + dt D)"
            )
        self._diag = model.M_rowadr + model.M_rownnz - 1  # diagonal of the sparse M (CSR)
        if self.implicit:  # the layout :meth:`mobility` relies on (rows end at the diagonal)
            d = mujoco.MjData(model)
            mujoco.mj_forward(model, d)
            full = np.zeros((model.nv, model.nv))
            mujoco.mj_fullM(model, d, full)
            if not np.array_equal(d.M[self._diag], np.diag(full)):
                raise RuntimeError(
                    "MuJoCo's sparse inertia layout is not the one expected "
                    "(row ends at the diagonal); the implicit sand force needs it"
                )
        nf = len(self.geoms)
        self._geom_ids, self._body_ids = np.array(self.geoms, int), np.array(self.bodies, int)
        # the lowest element's height above its foot's centre
        self._reach = [r * float(sphere_elements(n)[0][:, 2].min()) for r in self.radii]
        self._vel = np.zeros((nf, 6))  # mj_objectVelocity's rows: (angular, linear)
        self._rhs = np.empty((1 + 3 * nf, model.nv))  # mobility's right-hand sides
        self._X = np.empty_like(self._rhs)
        self._dt_damping = model.opt.timestep * model.dof_damping
        self._wet_sets: dict[tuple[int, ...], _WetSet] = {}
        self.last_force_n = np.zeros((nf, 3))
        self.last_iterations = 0  # Newton iterations of the last implicit solve
        self.last_residual_m_s = 0.0  # its velocity residual (max norm)
        self._last_u = None  # (time, feet, u, C, F) of the last solve: a warm start

    def apply(self, data: mujoco.MjData) -> None:
        """Set the feet's external forces (call after ``mj_step1``, before ``mj_step2``).

        Explicit: from the positions and velocities at the start of the step. Implicit: from
        the positions at the start and the velocities at the end of the step."""
        xfrc = data.xfrc_applied
        xfrc[self._body_ids] = 0.0
        self.last_force_n[:] = 0.0
        self.last_iterations, self.last_residual_m_s = 0, 0.0
        z = data.geom_xpos[:, 2]
        wet = [i for i, g in enumerate(self.geoms) if z[g] + self._reach[i] < self.surface_z_m]
        if not wet:  # no element under the surface
            return
        for j, i in enumerate(wet):
            mujoco.mj_objectVelocity(
                self.model, data, mujoco.mjtObj.mjOBJ_GEOM, self.geoms[i], self._vel[j], 0
            )
        vel = self._vel[: len(wet)]
        if self.implicit:
            force, torque = self._solve(data, wet, vel[:, :3])
        else:
            ft = [
                sphere_force(
                    data.geom_xpos[self.geoms[i]],
                    self.radii[i],
                    vel[j, 3:],
                    vel[j, :3],
                    self.surface_z_m,
                    self.medium,
                    self.n,
                )
                for j, i in enumerate(wet)
            ]
            force, torque = np.array([f for f, _ in ft]), np.array([t for _, t in ft])
        bodies = self._body_ids[wet]
        # about the bodies' centres of mass, where xfrc_applied acts
        arm_m = data.geom_xpos[self._geom_ids[wet]] - data.xipos[bodies]
        xfrc[bodies, :3] = force
        xfrc[bodies, 3:] = torque + _cross(arm_m, force)
        self.last_force_n[wet] = force

    def mobility(self, data: mujoco.MjData, wet: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(v_free (3k,) m/s, A (3k, 3k) m/s per N) of the ``k`` feet ``wet``: the centres'
        velocities at the end of this step without sand forces, and their change per force
        held on the centres over the step, ``A = dt J (M + dt D)^-1 J^T`` (``D`` the dofs'
        damping, which the Euler and implicitfast integrators take implicitly). ``data`` must
        be after ``mj_step1`` with the feet's ``xfrc_applied`` zero; this runs the actuation,
        acceleration and constraint stages (``mj_step2`` runs them again with the forces)."""
        m, dt = self.model, self.model.opt.timestep
        mujoco.mj_fwdActuation(m, data)
        mujoco.mj_fwdAcceleration(m, data)
        mujoco.mj_fwdConstraint(m, data)
        rhs, X = self._rhs[: 1 + 3 * len(wet)], self._X[: 1 + 3 * len(wet)]
        np.add(data.qfrc_smooth, data.qfrc_constraint, out=rhs[0])
        for k, i in enumerate(wet):
            mujoco.mj_jacGeom(m, data, rhs[1 + 3 * k : 4 + 3 * k], None, self.geoms[i])
        # H = L' D L by MuJoCo's sparse factorisation (dt D added to the diagonal of M),
        # then M and its factor (mj_step1's, copied) put back as mj_step2 expects them.
        # With Z = D^-1/2 L'^-1 [q; J^T], J H^-1 J^T = Z_J Z_J^T and J H^-1 q = Z_J Z_q.
        diag = self._diag
        saved = data.M[diag]
        factor = data.qLD.copy(), data.qLDiagInv.copy()
        data.M[diag] = saved + self._dt_damping
        mujoco.mj_factorM(m, data)
        mujoco.mj_solveM2(m, data, X, rhs, np.sqrt(data.qLDiagInv))
        Z = X[1:]
        v_free, A = rhs[1:] @ data.qvel + dt * (Z @ X[0]), dt * (Z @ Z.T)
        if self.constraint_aware:  # J H^-1 for :meth:`_constrained_mobility`
            mujoco.mj_solveM(m, data, Z, rhs[1:])
        data.M[diag] = saved
        data.qLD[:], data.qLDiagInv[:] = factor
        return v_free, A

    def _wet_set(self, wet: list[int]) -> _WetSet:
        """The constants of the wet feet ``wet`` (made once per set)."""
        key = tuple(wet)
        if key not in self._wet_sets:
            normals, share = sphere_elements(self.n)
            radii = np.array([self.radii[i] for i in wet])
            rel = np.ascontiguousarray((radii[:, None, None] * normals[None]).transpose(2, 0, 1))
            k = len(wet)
            # (w x n)_c = sum_d spin[c, e, d] w_d for element e's unit normal n
            nx, ny, nz = normals.T
            zero = np.zeros_like(nx)
            spin = (
                np.array([[zero, nz, -ny], [-nz, zero, nx], [ny, -nx, zero]])
                .transpose(0, 2, 1)
                .reshape(3 * self.n, 3)
            )
            nrm = np.ascontiguousarray(np.tile(normals, (k, 1)).T)  # (3, k n)
            normal = (nrm[:, None], nrm[2], nrm[2] ** 2, -2 * nrm[2], 1 / element_cap_sin(self.n))
            self._wet_sets[key] = _WetSet(
                feet=list(wet),
                geoms=self._geom_ids[wet],
                bodies=self._body_ids[wet],
                rel=rel,
                rel_a=rel[_ROLL1].copy(),
                rel_b=rel[_ROLL2].copy(),
                normal=normal,
                zeta_area=(self.medium.zeta_n_m3 * 4 * np.pi * radii**2 * share / np.pi)[:, None],
                eye=np.eye(3 * k),
                blocks=np.eye(k)[:, None, :, None],
                radii=radii,
                spin=spin,
            )
        return self._wet_sets[key]

    def _start(
        self,
        data: mujoco.MjData,
        wet: list[int],
        v_free: np.ndarray,
        A: np.ndarray,
        eye: np.ndarray,
    ) -> np.ndarray:
        """The Newton start of :meth:`_solve`: a Newton step off the last step's solution
        where the same feet were wet, else the last end velocity of the feet that were, else
        ``v_free``."""
        u = v_free.copy()
        prev = self._last_u
        if (
            prev is not None
            and abs(prev[0] + self.model.opt.timestep - data.time) < 1e-3 * self.model.opt.timestep
        ):
            if prev[1] == tuple(wet):  # predictor: a Newton step with the last step's F, C
                u_p, C_p, F_p = prev[2:]
                u = u_p + _gesv(eye - A @ C_p, v_free + A @ F_p - u_p)
            else:  # the last end velocity of the feet that were wet
                for j, i in enumerate(wet):
                    if i in prev[1]:
                        jp = prev[1].index(i)
                        u[3 * j : 3 * j + 3] = prev[2][3 * jp : 3 * jp + 3]
        return u

    def _elements(
        self, data: mujoco.MjData, wet: list[int], ang: np.ndarray
    ) -> tuple[_WetSet, np.ndarray, np.ndarray]:
        """(constants, ``scale_pi`` (k n,) N, element spin velocities (3, 1, k, n) m/s) of
        the feet ``wet`` at this state (angular velocities ``ang`` (k, 3), rad/s)."""
        ws = self._wet_set(wet)
        k, n = len(wet), self.n
        depth = self.surface_z_m - data.geom_xpos[ws.geoms, 2][:, None] - ws.rel[2]
        scale_pi = (ws.zeta_area * np.maximum(depth, 0.0)).ravel()  # zeta depth area / pi
        # w x rel for every element: the unit normals' cross-product matrices times r w
        spin = (ws.spin @ (ang.T * ws.radii)).reshape(3, 1, n, k).transpose(0, 1, 3, 2)
        return ws, scale_pi, spin

    def _force_jacobian(
        self, ws: _WetSet, scale_pi: np.ndarray, spin: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F (3k,) N, C = dF/du (3k, 3k) N s/m, element forces at u (3, k n) N) at the
        feet's centre velocities ``u`` (3k,): one :func:`_rft_grid` call for u and its three
        forward finite-difference probes u + h e_a (h = ``FD_STEP`` min(|u|, v0) per foot;
        the force is about homogeneous of degree 1 in u below v0)."""
        k, n, v0 = len(ws.feet), self.n, self.medium.v0_m_s
        uk = u.reshape(k, 3)
        lo = 1e-6 * v0
        h = np.array(
            [
                FD_STEP * min(max(math.sqrt(a * a + b * b + c * c), lo), v0)
                for a, b, c in uk.tolist()
            ]
        )
        probe = uk.T[:, None, :, None] + _PROBE[:, :, None, None] * h[:, None]
        vel = (probe + spin).reshape(3, 4, k * n)  # (component, probe, element)
        rows = _rft_grid(ws.normal, vel, scale_pi, v0)
        f = rows.reshape(3, 4, k, n).sum(axis=3)  # (component, probe, foot)
        dfdu = (f[:, 1:] - f[:, :1]) * (1.0 / h)  # (component b, probe a, foot)
        if k == 1:
            C = dfdu[:, :, 0]
        else:  # block diagonal: a foot's force depends on its own velocity
            C = (dfdu.transpose(2, 0, 1)[:, :, None, :] * ws.blocks).reshape(3 * k, 3 * k)
        return f[:, 0].T.ravel(), C, rows[:, 0]

    def _solve(
        self, data: mujoco.MjData, wet: list[int], ang: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(force (k, 3) N, torque (k, 3) N m about the centres) on the feet ``wet`` (angular
        velocities ``ang`` (k, 3), rad/s) at the end-of-step centre velocities u with
        ``u = V(F_rft(u))`` (MuJoCo's own step with the constraint forces responding,
        :meth:`_end_velocity`; ``constraint_aware=False``: ``V(F) = v_free + A F``): damped
        Newton with a finite-difference Jacobian of the force (:meth:`_force_jacobian`),
        started from a Newton step off the last step's solution (its force and Jacobian)
        where the same feet were wet, else from the last solution's or ``v_free``. The
        torque is that of the same element forces. Every foot's ``n`` elements are
        evaluated together (dry ones with zero depth give zero)."""
        v_free, A = self.mobility(data, wet)
        ws, scale_pi, spin = self._elements(data, wet, ang)
        if self.constraint_aware:
            J, P = self._feet_jacobians(wet)
            A = self._constrained_mobility(data, J, P, A)
            j_qvel = J @ data.qvel

        def evaluate(u):
            F, C, rows = self._force_jacobian(ws, scale_pi, spin, u)
            if self.constraint_aware:
                v_end = self._end_velocity(data, ws, P, j_qvel, F, rows)
                res = u - v_end
            else:
                res = u - v_free - A @ F
            return res, C, float(np.abs(res).max()), rows, F

        tol = NEWTON_TOL * self.medium.v0_m_s
        u = self._start(data, wet, v_free, A, ws.eye)
        res, C, err, rows, F = evaluate(u)
        it = 0
        while err > tol and it < NEWTON_MAX_ITER:
            it += 1
            du = _gesv(ws.eye - A @ C, -res)
            for _ in range(NEWTON_HALVINGS + 1):  # backtrack until the residual drops
                trial = evaluate(u + du)
                if trial[2] < err:
                    break
                du = 0.5 * du
            else:
                break
            u = u + du
            res, C, err, rows, F = trial
        self.last_iterations, self.last_residual_m_s = it, err
        self._last_u = (float(data.time), tuple(wet), u.copy(), C, F)
        return F.reshape(len(wet), 3), self._element_torque(ws, rows)

    def _element_torque(self, ws: _WetSet, rows: np.ndarray) -> np.ndarray:
        """Torque (k, 3) N m about the feet's centres of the element forces ``rows`` (3, k n)."""
        fr = rows.reshape(3, len(ws.feet), self.n)
        return (ws.rel_a * fr[_ROLL2] - ws.rel_b * fr[_ROLL1]).sum(axis=2).T

    def _feet_jacobians(self, wet: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """``J`` and ``P = J H^-1`` (3k, nv each) of the feet ``wet``: views of the rows
        :meth:`mobility` solved for this step (valid until its next call)."""
        k3 = 3 * len(wet)
        return self._rhs[1 : 1 + k3], self._X[1 : 1 + k3]

    def _constrained_mobility(
        self, data: mujoco.MjData, J: np.ndarray, P: np.ndarray, A: np.ndarray
    ) -> np.ndarray:
        """A_c (3k, 3k) m/s per N for a step with constraint rows, from the feet Jacobians
        ``J``, ``P = J H^-1`` and free mobility ``A`` of :meth:`mobility`: the
        feet's response to a force on their centres with the constraint force responding
        too, the rows not satisfied taken as quadratic with MuJoCo's ``efc_D`` (exact for
        sticking contacts, an approximation for sliding ones), so the accelerations are
        ``K^-1 (...)`` with ``K = M + J_c^T D_c J_c`` and

            A_c = dt J H^-1 M K^-1 J^T = A - dt (J H^-1 J_c^T) S^-1 (J_c M^-1 J^T),
            S = D_c^-1 + J_c M^-1 J_c^T   (Woodbury; M^-1 from MuJoCo's sparse factor).

        It serves as the Newton Jacobian only; the residual is MuJoCo's own step."""
        m, dt = self.model, self.model.opt.timestep
        active = data.efc_state[: data.nefc] != 0  # mjCNSTRSTATE_SATISFIED: no force
        if not active.any():
            return A
        Jc = np.zeros((data.nefc, m.nv))
        if mujoco.mj_isSparse(m):
            mujoco.mju_sparse2dense(
                Jc, data.efc_J, data.efc_J_rownnz, data.efc_J_rowadr, data.efc_J_colind
            )
        else:
            Jc[:] = data.efc_J.reshape(data.nefc, m.nv)
        Jc = np.ascontiguousarray(Jc[active])
        Y, W = np.empty_like(J), np.empty_like(Jc)
        mujoco.mj_solveM(m, data, Y, J)  # M^-1 J^T, as rows
        mujoco.mj_solveM(m, data, W, Jc)
        S = Jc @ W.T
        S[np.diag_indices(len(Jc))] += 1.0 / data.efc_D[active]
        return A - dt * (P @ Jc.T) @ _gesv(S, Jc @ Y.T)

    def _end_velocity(
        self,
        data: mujoco.MjData,
        ws: _WetSet,
        P: np.ndarray,
        j_qvel: np.ndarray,
        F: np.ndarray,
        rows: np.ndarray,
    ) -> np.ndarray:
        """The feet centres' end-of-step velocities (3k,) m/s when the sand's force ``F``
        (3k,) and its element torques act: MuJoCo's acceleration and constraint stages run
        with them in ``xfrc_applied``, then ``J (qvel + dt H^-1 (qfrc_smooth +
        qfrc_constraint))``: what ``mj_step2`` integrates under the Euler integrator (the
        twin's); under ``implicitfast`` the step also takes the derivatives of the fluid and
        actuator forces, which ``H = M + dt D`` leaves out (module docstring)."""
        m, dt = self.model, self.model.opt.timestep
        k = len(ws.feet)
        Fk = F.reshape(k, 3)
        arm_m = data.geom_xpos[ws.geoms] - data.xipos[ws.bodies]
        xfrc = data.xfrc_applied
        xfrc[ws.bodies, :3] = Fk
        xfrc[ws.bodies, 3:] = self._element_torque(ws, rows) + _cross(arm_m, Fk)
        mujoco.mj_fwdAcceleration(m, data)
        mujoco.mj_fwdConstraint(m, data)
        return j_qvel + dt * (P @ (data.qfrc_smooth + data.qfrc_constraint))
