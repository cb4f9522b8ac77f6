"""An independent 6-DOF integration of the same equations, for checking the MuJoCo coupling.

Fossen's vector form about the body origin (the CB), body FRD, earth NED, unit quaternion:

    (M_RB + M_A) nudot = -C_RB(nu) nu + tau_water(nu_r, delta) + M_A nudot_c + m_disp a_c
                         + g(eta) + tau_prop

with M_RB, C_RB from the mass, CG offset and inertia (Fossen 2011, Eqs. 3.44 and 3.63),
tau_water the coefficient sum (auvsim.physics.hydrodynamics, checked term by term elsewhere), the
current's nudot_c = -omega x nu_c + R^T a_c, and restoring forces from W at the CG and B at
the CB. Integrated with scipy's solve_ivp (DOP853) at tight tolerance. Nothing of MuJoCo or of
auvsim.physics.plugin is used here.
"""

import numpy as np
from scipy.integrate import solve_ivp

from auvsim.physics.currents import CurrentField
from auvsim.physics.hydrodynamics import PackedTerms, hydrodynamic_wrench


def skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class Reference:
    def __init__(self, vehicle, current_spec=None, gravity=9.81, buoyancy_n=None):
        mass, cg, inertia_cg = vehicle.mass_properties()
        self.m, self.rg = mass, cg
        s = skew(cg)
        self.io = inertia_cg - mass * s @ s
        m_rb = np.zeros((6, 6))
        m_rb[:3, :3] = mass * np.eye(3)
        m_rb[:3, 3:] = -mass * s
        m_rb[3:, :3] = mass * s
        m_rb[3:, 3:] = self.io
        self.ma = vehicle.coefficients.added_mass_matrix()
        self.minv = np.linalg.inv(m_rb + self.ma)
        self.terms = PackedTerms(vehicle.coefficients)
        self.weight = mass * gravity
        self.buoyancy = vehicle.spec.buoyancy_n if buoyancy_n is None else buoyancy_n
        self.m_disp = self.buoyancy / gravity if gravity > 0 else 0.0
        self.current = CurrentField(current_spec) if current_spec is not None else None
        self.torque_per_thrust = vehicle.spec.torque_per_thrust_m

    def rhs(self, t, x, rudder, stern, thrust):
        q, nu = x[3:7], x[7:13]
        rot = quat_to_rot(q)
        if self.current is not None:
            self.current.update(t)
            vc, ac = self.current.velocity_ned, self.current.acceleration_ned
        else:
            vc = ac = np.zeros(3)
        v, w = nu[:3], nu[3:]
        nu_c = rot.T @ vc
        nu_r = np.concatenate([v - nu_c, w])
        tau = hydrodynamic_wrench(self.terms, nu_r, rudder(t), stern(t))
        nudot_c = np.concatenate([-np.cross(w, nu_c) + rot.T @ ac, np.zeros(3)])
        tau = tau + self.ma @ nudot_c
        tau[:3] += self.m_disp * rot.T @ ac
        c_rb = np.zeros(6)
        c_rb[:3] = self.m * np.cross(w, v) + self.m * np.cross(w, np.cross(w, self.rg))
        c_rb[3:] = self.m * np.cross(self.rg, np.cross(w, v)) + np.cross(w, self.io @ w)
        fg = rot.T @ np.array([0.0, 0.0, self.weight])
        fb = rot.T @ np.array([0.0, 0.0, -self.buoyancy])
        g = np.concatenate([fg + fb, np.cross(self.rg, fg)])
        th = thrust(t)
        prop = np.array([th, 0.0, 0.0, self.torque_per_thrust * th, 0.0, 0.0])
        nudot = self.minv @ (tau - c_rb + g + prop)
        pos_dot = rot @ v
        _qw, _qx, _qy, _qz = q
        omega = np.array(
            [
                [0, -w[0], -w[1], -w[2]],
                [w[0], 0, w[2], -w[1]],
                [w[1], -w[2], 0, w[0]],
                [w[2], w[1], -w[0], 0],
            ]
        )
        q_dot = 0.5 * omega @ q
        return np.concatenate([pos_dot, q_dot, nudot])

    def integrate(self, t_eval, x0, rudder, stern, thrust, rtol=1e-10, atol=1e-10, max_step=0.01):
        return solve_ivp(
            self.rhs,
            (t_eval[0], t_eval[-1]),
            x0,
            method="DOP853",
            t_eval=t_eval,
            args=(rudder, stern, thrust),
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
