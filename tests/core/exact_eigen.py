"""An independent reference for the gyrostat's eigenvalues: exact rational matrices, high-precision roots.

The linear equations (PHYSICS.md, "Extensions: wheel, dampers"), written out again here from the
physics rather than taken from core: for the block of a few states, the state matrix in exact
rational arithmetic (Fraction, from the float inputs exactly as given), its characteristic
polynomial exactly (Faddeev-LeVerrier), then each root by Newton's method in 100-digit decimal
arithmetic from a starting guess. No floating-point eigensolver is involved, so the roots carry
the physics' own real parts however stiff the damper (the 1 / c decay of a locked sphere, the K / D
creep of a stiff rate damper).
"""

from decimal import Decimal, getcontext
from fractions import Fraction

PRECISION = 100


def _f(x) -> Fraction:
    return Fraction(float(x))


def block_matrices(moments, n_rad_s, hz_n_m_s=0.0, sphere=None, rate=None):
    """{'roll_yaw': A, 'pitch': A} as lists of Fraction rows.

    States: roll-yaw [ax, ay, ax', ay'] (+ [sx, sy]), pitch [az, az'] (+ [sz]). sphere = (Jd, c),
    rate = (dx, dy, dz). Equations (body inertia I, mean motion n, pitch wheel hz):
        Ix ax'' = -(n^2 (Iz - Iy) + n hz) ax - (n (Iz - Iy - Ix) + hz) ay' - dx ax' + c sx
        Iy ay'' = -(4 n^2 (Iz - Ix) + n hz) ay - (n (Ix + Iy - Iz) - hz) ax' - dy ay' + c sy
        Iz az'' = -3 n^2 (Iy - Ix) az - dz az' + c sz
        s' = -(c / Jd) s - n e3 x s - (alpha'' + n e3 x alpha')      (e3 x v = (-vy, vx, 0))
    """
    ix, iy, iz = (_f(v) for v in moments)
    n, hz = _f(n_rad_s), _f(hz_n_m_s)
    dx, dy, dz = (_f(v) for v in (rate or (0.0, 0.0, 0.0)))
    jd, c = (_f(sphere[0]), _f(sphere[1])) if sphere is not None else (None, Fraction(0))
    # accelerations as linear forms over (ax, ay, ax', ay', sx, sy) and (az, az', sz)
    axdd = [-(n * n * (iz - iy) + n * hz) / ix, Fraction(0), -dx / ix, -(n * (iz - iy - ix) + hz) / ix, c / ix,
            Fraction(0)]
    aydd = [Fraction(0), -(4 * n * n * (iz - ix) + n * hz) / iy, -(n * (ix + iy - iz) - hz) / iy, -dy / iy,
            Fraction(0), c / iy]
    azdd = [-3 * n * n * (iy - ix) / iz, -dz / iz, c / iz]
    if sphere is None:
        ry = [[0, 0, 1, 0], [0, 0, 0, 1], axdd[:4], aydd[:4]]
        pitch = [[0, 1], azdd[:2]]
    else:
        k = c / jd
        # sx' = -k sx + n sy - axdd + n ay' ; sy' = -k sy - n sx - aydd - n ax'
        sx = [-v for v in axdd]
        sx[3] += n
        sx[4] -= k
        sx[5] += n
        sy = [-v for v in aydd]
        sy[2] -= n
        sy[5] -= k
        sy[4] -= n
        ry = [[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], axdd, aydd, sx, sy]
        sz = [-v for v in azdd]
        sz[2] -= k
        pitch = [[0, 1, 0], azdd, sz]
    as_fr = lambda rows: [[Fraction(v) for v in r] for r in rows]  # noqa: E731
    return {"roll_yaw": as_fr(ry), "pitch": as_fr(pitch)}


def characteristic_polynomial(a):
    """Coefficients of det(lambda E - A), highest power first (Faddeev-LeVerrier, exact)."""
    size = len(a)
    coeffs = [Fraction(1)]
    m = [[Fraction(0)] * size for _ in range(size)]
    for k in range(1, size + 1):
        # M_k = A M_{k-1} + c_{k-1} E; c_k = -tr(A M_k) / k
        prev = coeffs[-1]
        m = [[sum(a[i][j] * m[j][col] for j in range(size)) + (prev if i == col else 0) for col in range(size)]
             for i in range(size)]
        am = [[sum(a[i][j] * m[j][col] for j in range(size)) for col in range(size)] for i in range(size)]
        coeffs.append(-sum(am[i][i] for i in range(size)) / k)
    return coeffs


def _dec(x: Fraction) -> Decimal:
    return Decimal(x.numerator) / Decimal(x.denominator)


def newton_root(coeffs, guess: complex, iterations: int = 200):
    """The root of the polynomial nearest guess's basin, as (re, im) Decimals (100 digits)."""
    getcontext().prec = PRECISION
    cs = [_dec(c) for c in coeffs]
    re, im = Decimal(repr(guess.real)), Decimal(repr(guess.imag))
    for _ in range(iterations):
        pr, pi = Decimal(0), Decimal(0)
        dr, di = Decimal(0), Decimal(0)
        for c in cs:  # Horner for p and p'
            dr, di = dr * re - di * im + pr, dr * im + di * re + pi
            pr, pi = pr * re - pi * im + c, pr * im + pi * re
        den = dr * dr + di * di
        if den == 0:
            break
        sr, si = (pr * dr + pi * di) / den, (pi * dr - pr * di) / den
        re, im = re - sr, im - si
        if abs(sr) + abs(si) <= (abs(re) + abs(im)) * Decimal(10) ** (-(PRECISION - 10)):
            break
    return re, im


def reference_eigenvalues(moments, n_rad_s, guesses, hz_n_m_s=0.0, sphere=None, rate=None):
    """{block: [(re, im) Decimal]} the exact model's roots nearest each guess of that block."""
    out = {}
    for name, a in block_matrices(moments, n_rad_s, hz_n_m_s, sphere, rate).items():
        poly = characteristic_polynomial(a)
        out[name] = [newton_root(poly, complex(g)) for g in guesses[name]]
    return out


def main() -> None:  # pragma: no cover - a table for people: python -m tests.core.exact_eigen
    """The issue's design against the reference: slowest decay rate by eig, by core, exactly, per coefficient."""
    import numpy as np

    from core.gyrostat.model import RateDamper, SphericalDamper, block_states, gyrostat_linear_model
    from core.orbit import circular_orbit

    n = circular_orbit(altitude_m=500e3).mean_motion_rad_s
    body = [100.0, 200.0, 250.0]
    print("kind       c (N m s)  eig of A (1/s)   core (1/s)      exact (1/s)     core rel err  stated accuracy  "
          "verdict")
    for kind in ("spherical", "rate"):
        for c in (1e-3, 1e-1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e8, 1e10, 1e12):
            d = SphericalDamper(5.0, c) if kind == "spherical" else RateDamper((c, c, c))
            m = gyrostat_linear_model(body, n, None, d)
            a = m.state_matrix
            plain = float(np.min(-np.linalg.eigvals(a).real))
            ry, pitch = block_states(d)
            ours = m.block_eigenvalues or tuple(np.linalg.eigvals(a[np.ix_(b, b)]) for b in (ry, pitch))
            ref = reference_eigenvalues(body, n, {"roll_yaw": ours[0], "pitch": ours[1]},
                                        sphere=(5.0, c) if kind == "spherical" else None,
                                        rate=(c, c, c) if kind == "rate" else None)
            exact = min(-float(re) for roots in ref.values() for re, _ in roots)
            acc = m.conditioning.slowest_decay_relative_accuracy if m.conditioning else None
            err = abs(m.slowest_decay_rate_1_s - exact) / exact
            print(f"{kind:9s} {c:9.0e}  {plain:14.6e}  {m.slowest_decay_rate_1_s:14.6e}  {exact:14.6e}  {err:11.1e}  "
                  f"{'eig' if acc is None else f'{acc:.1e}':>15s}  {m.verdict}")


if __name__ == "__main__":
    main()
