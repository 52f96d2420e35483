"""Benchmark: build a default-resolution waverider mesh with its volume (target <= 5 ms).

Prints the panel count, the median build time, panels per second, and the speed-up over a naive
construction of the same mesh with one Python loop iteration per point and per panel, run in the
same process. Run: ``python benchmarks/bench_waverider_mesh.py`` (single core is what counts:
set OMP_NUM_THREADS=1 if numpy is linked to a threaded BLAS; nothing here calls BLAS).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from aga_studio.physics.waverider import (
    DEFAULT_N_NOSE,
    DEFAULT_N_RIM,
    DEFAULT_N_SPAN,
    DEFAULT_N_STREAM,
    build_waverider,
)

# Paper Table 2 Soln 1 length, width and bluntness; theta, delta, m, n inside the design space.
SHAPE = dict(
    length_m=20.0, width_m=4.1509, theta_deg=5.0, delta_deg=4.0, m=0.5, n=0.5, nose_radius_m=0.10
)


def naive_mesh_volume(
    length_m,
    width_m,
    theta_deg,
    delta_deg,
    m,
    n,
    nose_radius_m,
    n_stream=DEFAULT_N_STREAM,
    n_span=DEFAULT_N_SPAN,
    n_rim=DEFAULT_N_RIM,
    n_nose=DEFAULT_N_NOSE,
):
    """The same mesh as waverider._waverider_mesh, point by point and panel by panel.

    Returns (number of panels, volume, wetted area) computed with plain Python loops.
    """
    tt, td = math.tan(math.radians(theta_deg)), math.tan(math.radians(delta_deg))
    rn = nose_radius_m
    a_coef = 0.5 * width_m / length_m**n
    blunt = rn > 0.0
    q = n_rim if blunt else 0
    s = n_span
    p = 2 * q + s + 1
    k = 2 * p - 2
    n_cap = n_nose + 1 if blunt else 1
    ns = n_cap + n_stream
    etas = [math.sin(0.5 * math.pi * (-1.0 + 2.0 * j / s)) for j in range(s + 1)]
    etas[0], etas[s // 2], etas[-1] = -1.0, 0.0, 1.0
    x1 = length_m * (1.0 / n_stream) ** 2
    psi1 = math.atan2(1.0, n * a_coef * x1 ** (n - 1.0))

    def point(st, pos):
        """Loop point `pos` of station `st` (loop: top half-profile, then bottom reversed)."""
        if pos < p:
            j, sign = pos, 1.0
        else:
            j, sign = 2 * p - 2 - pos, -1.0
        if st < n_cap:  # tip stations
            if not blunt:
                return (0.0, 0.0, 0.0)
            if q <= j <= q + s:
                return (0.0, 0.0, sign * rn)
            qq = j if j < q else p - 1 - j
            side = -1.0 if j < q else 1.0
            phi = 0.5 * math.pi * qq / q
            psi = psi1 * st / n_nose
            c = rn * math.cos(phi)
            return (-math.cos(psi) * c, side * math.sin(psi) * c, sign * rn * math.sin(phi))
        x = length_m * ((st - n_cap + 1) / n_stream) ** 2
        yp = a_coef * x**n
        if q <= j <= q + s and not (blunt and j in (q, q + s)):
            eta = etas[j - q]
            ae = abs(eta)
            if sign > 0:
                return (x, eta * yp, -x * td * ae ** (1.0 / n) + rn)
            em = ae ** (1.0 / m)
            return (x, eta * yp, -x * (tt * (1.0 - em) + td * em) - rn)
        qq = j if j < q + 1 else p - 1 - j
        side = -1.0 if j < q + 1 else 1.0
        phi = 0.5 * math.pi * qq / q
        cphi = 0.0 if qq == q else rn * math.cos(phi)
        sphi = rn if qq == q else rn * math.sin(phi)
        dyp = n * a_coef * x ** (n - 1.0)
        hyp = math.sqrt(1.0 + dyp * dyp)
        nux, nuy = (-dyp / hyp, 1.0 / hyp) if st < ns - 1 else (0.0, hyp)
        return (x + nux * cphi, side * (yp + nuy * cphi), -x * td + sign * sphi)

    def vid(st, pos):
        """Canonical (welded) id of a grid point."""
        if st < n_cap:
            if not blunt:
                return 0
            if q <= pos <= q + s:
                return q
            if 2 * p - 2 - q - s <= pos <= 2 * p - 2 - q:
                return 2 * p - 2 - q
            if st == 0 and p - 1 <= pos <= p - 1 + q - 1 and pos != p - 1:
                return 2 * p - 2 - (pos - (p - 1))
            if st == 0 and p - 1 - (q - 1) <= pos <= p - 1:
                return p - 1 - pos
        return st * k + pos

    def triangle(i0, i1, i2):
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = pts[i0], pts[i1], pts[i2]
        ux, uy, uz = bx - ax, by - ay, bz - az
        vx, vy, vz = cx - ax, cy - ay, cz - az
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        area = 0.5 * math.sqrt(nx * nx + ny * ny + nz * nz)
        vol = (ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)) / 6
        return area, vol

    pts = {}
    for st in range(ns):
        for pos in range(k):
            i = vid(st, pos)
            if i not in pts:
                pts[i] = point(st, pos)
    n_panels, volume, wetted = 0, 0.0, 0.0
    for st in range(ns - 1):
        for pos in range(k):
            a, b = vid(st, pos), vid(st, (pos + 1) % k)
            c, d = vid(st + 1, (pos + 1) % k), vid(st + 1, pos)
            for tri in ((a, c, b), (a, d, c)):
                if len(set(tri)) == 3:
                    area, vol = triangle(*tri)
                    n_panels += 1
                    volume += vol
                    wetted += area
    for j in range(p - 1):
        t0, t1 = vid(ns - 1, j), vid(ns - 1, j + 1)
        b0, b1 = vid(ns - 1, (2 * p - 2 - j) % k), vid(ns - 1, (2 * p - 3 - j) % k)
        for tri in ((t0, b1, t1), (t0, b0, b1)):
            if len(set(tri)) == 3:
                _, vol = triangle(*tri)
                n_panels += 1
                volume += vol
    return n_panels, volume, wetted


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200, help="timed builds (vectorized)")
    parser.add_argument("--naive-repeat", type=int, default=5, help="timed builds (naive)")
    args = parser.parse_args()

    def vectorized():
        shape = build_waverider(**SHAPE)
        return shape.mesh.n_panels, shape.mesh.volume_m3, shape.mesh.wetted_area_m2

    n_panels, volume, wetted = vectorized()  # warm-up
    n_naive, vol_naive, wet_naive = naive_mesh_volume(**SHAPE)
    t_vec = _median_time(vectorized, args.repeat)
    t_naive = _median_time(lambda: naive_mesh_volume(**SHAPE), args.naive_repeat)
    print(f"shape: {SHAPE}")
    print(
        f"resolution: n_stream={DEFAULT_N_STREAM} n_span={DEFAULT_N_SPAN} "
        f"n_rim={DEFAULT_N_RIM} n_nose={DEFAULT_N_NOSE}"
    )
    print(f"panels: {n_panels}   volume: {volume:.6f} m^3   wetted area: {wetted:.6f} m^2")
    print(
        f"same mesh, naive loop: panels {n_naive}, volume rel. diff "
        f"{abs(vol_naive / volume - 1):.1e}, wetted rel. diff {abs(wet_naive / wetted - 1):.1e}"
    )
    verdict = "met" if t_vec <= 5e-3 else "MISSED"
    print(
        f"vectorized build + volume: median {1e3 * t_vec:.3f} ms  "
        f"({n_panels / t_vec:,.0f} panels/s; target <= 5 ms: {verdict})"
    )
    print(
        f"naive per-panel Python loop: median {1e3 * t_naive:.1f} ms  "
        f"({n_naive / t_naive:,.0f} panels/s)"
    )
    print(f"speed-up vectorized / naive: {t_naive / t_vec:.0f}x")


if __name__ == "__main__":
    main()
