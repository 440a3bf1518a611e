#!/usr/bin/env python3
"""One-step amplification matrices of tephra's contact integration, and the largest stable
omega*dt they allow, against plain velocity Verlet with the lagged (half-step) velocity, as
LIGGGHTS' nve/sphere integrates.  See docs/stability.md for the derivation.

Each scheme is written as the code does the step, on one modal coordinate of unit mass and
unit frequency (omega = 1, so z = omega*dt); the matrix is obtained by applying the step to
the unit vectors of the state, and the bound is the smallest z at which its spectral radius
exceeds 1 (scanned, then bisected).  Run: python3 amplification.py > amplification.txt
"""
import numpy as np

TOL = 1e-9  # spectral radius above 1 + TOL counts as growth


def matrix(step, n):
    return np.array([step(np.eye(n)[k]) for k in range(n)]).T


def radius(m):
    return max(abs(np.linalg.eigvals(m)))


def bound(make, hi=4.0, scan=1600):
    """Smallest z in (0, hi] with spectral radius > 1 (inf if none)."""
    zs = np.linspace(hi / scan, hi, scan)
    prev = 0.0
    for z in zs:
        if radius(make(z)) > 1 + TOL:
            a, b = prev, z
            for _ in range(60):
                m = 0.5 * (a + b)
                if radius(make(m)) > 1 + TOL:
                    b = m
                else:
                    a = m
            return a
        prev = z
    return np.inf


def normal(z, zeta, velocity):
    """Damped linear contact a = -x - 2 zeta v_d.  State (x, v, a) after a step.

    The drift gives v_half = v + dt/2 a, x' = x + dt v_half; the forces see v_d = v_half
    (lagged: LIGGGHTS, tephra `velocity: lagged`) or v_d = v_half + dt/2 a (predicted: tephra
    `velocity: predicted`; the code adds the single-precision copy of the last force, which
    the correction subtracts again: exactly this map up to rounding); the correction is
    v' = v_half + dt/2 a'."""
    h = 0.5 * z

    def step(s):
        x, v, a = s
        vh = v + h * a
        x1 = x + z * vh
        vd = vh + h * a if velocity == "predicted" else vh
        a1 = -x1 - 2 * zeta * vd
        return np.array([x1, vh + h * a1, a1])

    return matrix(step, 3)


def tangential(z, zeta, scheme):
    """Sticking tangential spring on the slip u of the contact point (its modal mass carries
    the rotation: (2/7) m for a sphere on a wall), a = -xi - 2 zeta u_d.  State (H, u, a).

    'liggghts' / tephra lagged: xi' = xi + dt u_half, the forces see u_half (H holds xi).
    'tephra-predicted': u_p = u_half + dt/2 a, trial xi' = H + dt/2 u_p, and the history keeps
    H' = xi' + dt/2 u_p (the trapezoidal rule on the predicted velocities,
    contact/tangential.rs)."""
    h = 0.5 * z

    def step(s):
        H, u, a = s
        uh = u + h * a
        if scheme == "tephra-predicted":
            up = uh + h * a
            xi = H + h * up
            H1 = xi + h * up
        else:
            up = uh
            xi = H + z * up
            H1 = xi
        a1 = -xi - 2 * zeta * up
        return np.array([H1, uh + h * a1, a1])

    return matrix(step, 3)


def implicit_own(z, zeta, n):
    """Candidate examined and rejected (docs/stability.md): each of n equal contacts on one
    particle takes its damping implicitly with its own effective mass, the others' forces
    from the prediction.  Per contact a = -x - 2 zeta v_d; the mode has n of them."""
    h = 0.5 * z

    def step(s):
        x, v, a, f_prev = s  # f_prev: one contact's last force (elastic + damping)
        vh = v + h * a
        x1 = x + z * vh
        # the prediction with this contact's last force replaced by its new elastic force,
        # the damping solved for: v_d = vh + h (a - f_prev + (-x1) - 2 zeta v_d)
        vd = (vh + h * (a - f_prev - x1)) / (1 + 2 * zeta * h)
        f1 = -x1 - 2 * zeta * vd
        a1 = n * f1
        return np.array([x1, vh + h * a1, a1, f1])

    return matrix(step, 4)


def zeta_of(e):
    """Damping ratio of a linear contact of restitution e (physics.md §6b)."""
    l = np.log(e)
    return -l / np.sqrt(np.pi**2 + l * l)


ES = [0.01, 0.06, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99]
SQ56 = np.sqrt(5.0 / 6.0)


def main():
    print("(a) one damped linear contact: omega*dt bound against zeta")
    print("    Hooke: zeta = zeta(e); Hertz linearized about its overlap: omega from the tangent")
    print("    stiffness 2 Y* sqrt(R* delta), zeta_lin = sqrt(5/6) zeta(e)")
    print("| e | zeta | Hooke lagged (= LIGGGHTS, = 2(sqrt(1+z^2)-z)) | Hooke predicted | Hertz zeta_lin | Hertz lagged | Hertz predicted |")
    print("|---|---|---|---|---|---|---|")
    for e in ES:
        zt = zeta_of(e)
        zl = SQ56 * zt
        b = [bound(lambda z: normal(z, q, v)) for q in (zt, zl) for v in ("lagged", "predicted")]
        closed = 2 * (np.sqrt(1 + zt * zt) - zt)
        assert abs(b[0] - closed) < 1e-6, (b[0], closed)
        print(f"| {e} | {zt:.4f} | {b[0]:.4f} | {b[1]:.4f} | {zl:.4f} | {b[2]:.4f} | {b[3]:.4f} |")

    print()
    print("(b) sticking tangential spring coupled to rotation, sphere on a wall")
    print("    mode mass (2/7) m: omega_t = sqrt(3.5 k_t/m); Hertz-Mindlin gamma_t = 2 sqrt(5/6) zeta sqrt(k_t m)")
    print("    gives zeta_t = sqrt(5/6) sqrt(3.5) zeta (Hooke: k_t = k_n, gamma_t = gamma_n, zeta_t = sqrt(3.5) zeta);")
    print("    omega_t/omega_n = sqrt(3.5 k_t/k_n,tangent) = 1.734 sand on aluminium (4G*/Y* = 0.859),")
    print("    1.793 sand on sand (nu = 0.15, 4G*/Y* = 0.919).  Bound in omega_t*dt, then in omega_n*dt")
    print("    for sand on aluminium (Hertz).  Without tangential damping (zeta_t = 0) the predicted")
    print("    scheme has no stable step: its spectral radius is above 1 for every dt > 0.")
    print("| e | zeta_t (Hertz) | LIGGGHTS = tephra lagged, omega_t dt | tephra predicted, omega_t dt | LIGGGHTS, omega_n dt | tephra predicted, omega_n dt |")
    print("|---|---|---|---|---|---|")
    ratio = 1.734
    for e in ES:
        zt = SQ56 * np.sqrt(3.5) * zeta_of(e)
        bl = bound(lambda z: tangential(z, zt, "liggghts"))
        bp = bound(lambda z: tangential(z, zt, "tephra-predicted"))
        print(f"| {e} | {zt:.4f} | {bl:.4f} | {bp:.4f} | {bl / ratio:.4f} | {bp / ratio:.4f} |")
    for zt in (0.0,):
        for z in (0.05, 0.1, 0.3, 1.0):
            r = radius(tangential(z, zt, "tephra-predicted"))
            print(f"    zeta_t = 0, omega_t dt = {z}: predicted spectral radius {r:.8f} (lagged {radius(tangential(z, zt, 'liggghts')):.8f})")

    print()
    print("(c) n equal contacts on one particle (Hooke, damping proportional to stiffness):")
    print("    the stiffest mode has omega = sqrt(a) omega_1 and zeta = sqrt(a) zeta(e), a the modal")
    print("    stiffness in units of one contact's (a = n for n contacts in line).  Bound in the")
    print("    single contact's omega_1*dt; 'implicit own' = the rejected per-contact implicit damping.")
    print("| e | a | lagged (= LIGGGHTS) | predicted | implicit own |")
    print("|---|---|---|---|---|")
    for e in (0.1, 0.5, 0.9):
        for a in (1, 2, 4, 6, 12):
            zt = zeta_of(e)
            za = np.sqrt(a) * zt
            bl = bound(lambda z: normal(z, za, "lagged")) / np.sqrt(a)
            bp = bound(lambda z: normal(z, za, "predicted")) / np.sqrt(a)
            bi = bound(lambda z: implicit_own(z, zt, a))
            print(f"| {e} | {a} | {bl:.4f} | {bp:.4f} | {bi:.4f} |")


if __name__ == "__main__":
    main()
