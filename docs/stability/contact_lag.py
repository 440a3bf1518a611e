#!/usr/bin/env python3
"""A contact spring on a plate's surface node, coupled with the wall one step late: the
spectral radius of one coupled step for the plate integrators of tephra's coupling.  See
docs/coupling.md, "The contact spring in the plate's solve".

Model: one surface node of mass M = 1 held by the plate with stiffness K = W^2, a contact
spring kc = wc^2 to a particle heavy enough to stand still, and the contact's dashpot on the
node acting alone after the step (w -> w e^{-g}, g = gamma dt / M), as the coupling does it.
The DEM evaluates the contact at t_{n+1} with the wall where the plate was at t_n, so the
interval's booked mean force is -kc (u_{n-1} + u_n)/2.  Time unit: dt = 1.

Schemes:
  explicit  the node integrated exactly over the step (central-difference sub-steps that
            resolve it) under the lagged mean force, the dashpot continuous within the step;
  lagged    Newmark average acceleration, the load at the step's end only (its start takes
            the last step's), under the lagged mean force: the scheme before the repair;
  held      the same with the load held over the step (lumped mass);
  synchronous  held load, and the force corrected to the node's own trajectory: the
            trapezoid -kc (u_n + u_{n+1})/2, its u_{n+1} part solved with the step.
Run: python3 contact_lag.py
"""
import numpy as np


def expm(a):
    w, v = np.linalg.eig(a)
    return (v @ np.diag(np.exp(w)) @ np.linalg.inv(v)).real


def radius(a):
    return max(abs(np.linalg.eigvals(a)))


def explicit(W, wc, g):
    K, kc = W * W, wc * wc
    b = np.array([[0.0, 1.0, 0.0], [-K, -g, 1.0], [0.0, 0.0, 0.0]])
    e = expm(b)  # state (u, v) and a constant force, over the step
    fu = np.array([-kc / 2, 0.0, -kc / 2])  # force from (u_n, v_n, u_{n-1})
    a = np.zeros((3, 3))
    a[0] = np.r_[e[0, :2], 0.0] + e[0, 2] * fu
    a[1] = np.r_[e[1, :2], 0.0] + e[1, 2] * fu
    a[2] = [1.0, 0.0, 0.0]
    return radius(a)


def lagged(W, wc, g):
    # state (u, v, a, u_{n-1}); M a1 + K u1 = f1, f1 = -kc (u_{n-1} + u_n)/2
    K, kc, beta, gam = W * W, wc * wc, 0.25, 0.5
    d = 1 + K * beta
    a1 = np.array([-K - kc / 2, -K, -K * (0.5 - beta), -kc / 2]) / d
    u1 = np.array([1.0, 1.0, 0.5 - beta, 0.0]) + beta * a1
    v1 = (np.array([0.0, 1.0, 1 - gam, 0.0]) + gam * a1) * np.exp(-g)
    return radius(np.array([u1, v1, a1, [1.0, 0.0, 0.0, 0.0]]))


def held(W, wc, g, synchronous):
    # state (u, v, u_{n-1}); trapezoid with the load f held: u1 - u0 = v0 + (2f - K(u0+u1))/4
    K, kc = W * W, wc * wc
    cu, cm, c1 = (-kc / 2, 0.0, -kc / 2) if synchronous else (-kc / 2, -kc / 2, 0.0)
    d = 1 + K / 4 - c1 / 2
    u1 = np.array([1 - K / 4 + cu / 2, 1.0, cm / 2]) / d
    v1 = (2 * (u1 - np.array([1.0, 0.0, 0.0])) - np.array([0.0, 1.0, 0.0])) * np.exp(-g)
    return radius(np.array([u1, v1, [1.0, 0.0, 0.0]]))


SCHEMES = {
    "explicit": explicit,
    "lagged": lagged,
    "held": lambda W, wc, g: held(W, wc, g, False),
    "synchronous": lambda W, wc, g: held(W, wc, g, True),
}

if __name__ == "__main__":
    wcs = [1, 3, 6, 10, 30]
    for g in [0.0, 1.0, 10.0]:
        print(f"dashpot g = gamma dt/M = {g:g}; columns: contact wc dt = {wcs}")
        for W in [0.5, 2.0, 6.0, 20.0]:
            cells = []
            for name, f in SCHEMES.items():
                cells.append(f"{name} " + " ".join(f"{f(W, wc, g):6.3f}" for wc in wcs))
            print(f"  plate W dt = {W:4.1f}:  " + " | ".join(cells))
