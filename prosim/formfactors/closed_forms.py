"""Closed-form view factors from Howell's catalogue, evaluated in 40-digit arithmetic.

The references the methods are judged against. The formulas cancel badly at the extremes
(plates far apart, thin strips), so they are evaluated with mpmath and rounded to float
once, at the end. Catalogue numbers: J. R. Howell, *A Catalog of Radiation Heat Transfer
Configuration Factors* (3rd ed.).
"""
from __future__ import annotations

import mpmath as mp

from ..errors import FormFactorError

DIGITS = 40


def parallel_rectangles(a: float, b: float, c: float) -> float:
    """C-11: from an a x b rectangle to an identical one directly opposite at distance c."""
    with mp.workdps(DIGITS):
        X, Y = mp.mpf(a) / c, mp.mpf(b) / c
        value = 2 / (mp.pi * X * Y) * (
            mp.log(mp.sqrt((1 + X ** 2) * (1 + Y ** 2) / (1 + X ** 2 + Y ** 2)))
            + X * mp.sqrt(1 + Y ** 2) * mp.atan(X / mp.sqrt(1 + Y ** 2))
            + Y * mp.sqrt(1 + X ** 2) * mp.atan(Y / mp.sqrt(1 + X ** 2))
            - X * mp.atan(X) - Y * mp.atan(Y))
        return float(value)


def perpendicular_rectangles(length: float, width_from: float, width_to: float) -> float:
    """C-14: between rectangles at 90 degrees sharing an edge of ``length``; from the one of
    ``width_from`` to the one of ``width_to``."""
    with mp.workdps(DIGITS):
        H, W = mp.mpf(width_to) / length, mp.mpf(width_from) / length
        A = (1 + W ** 2) * (1 + H ** 2) / (1 + W ** 2 + H ** 2)
        B = W ** 2 * (1 + W ** 2 + H ** 2) / ((1 + W ** 2) * (W ** 2 + H ** 2))
        C = H ** 2 * (1 + H ** 2 + W ** 2) / ((1 + H ** 2) * (H ** 2 + W ** 2))
        value = 1 / (mp.pi * W) * (
            W * mp.atan(1 / W) + H * mp.atan(1 / H)
            - mp.sqrt(H ** 2 + W ** 2) * mp.atan(1 / mp.sqrt(H ** 2 + W ** 2))
            + mp.log(A * B ** (W ** 2) * C ** (H ** 2)) / 4)
        return float(value)


def coaxial_discs(r_from: float, r_to: float, distance: float) -> float:
    """C-41: between parallel coaxial discs ``distance`` apart."""
    with mp.workdps(DIGITS):
        R1, R2 = mp.mpf(r_from) / distance, mp.mpf(r_to) / distance
        X = 1 + (1 + R2 ** 2) / R1 ** 2
        return float((X - mp.sqrt(X ** 2 - 4 * (R2 / R1) ** 2)) / 2)


def coaxial_cylinders(r_inner: float, r_outer: float, length: float) -> float:
    """From the outside of a cylinder to the inside of a coaxial one of the same length
    (the catalogue's entry for a cylinder within a coaxial cylinder, Section C; it gives
    the factor from the outer to the inner one, F_21, and this is F_12 = F_21 r_2 / r_1 by
    reciprocity). Tested against faceted prisms, whose exact factors approach it as
    1 / sides^2."""
    if not 0 < r_inner < r_outer or length <= 0:
        raise FormFactorError(f"radii {r_inner!r}, {r_outer!r} and length {length!r}: give "
                              "0 < r_inner < r_outer and a length above 0")
    with mp.workdps(DIGITS):
        R, L = mp.mpf(r_outer) / r_inner, mp.mpf(length) / r_inner
        A, B = L ** 2 + R ** 2 - 1, L ** 2 - R ** 2 + 1
        outer_to_inner = 1 / R - 1 / (mp.pi * R) * (
            mp.acos(B / A) - 1 / (2 * L) * (
                mp.sqrt((A + 2) ** 2 - (2 * R) ** 2) * mp.acos(B / (R * A))
                + B * mp.asin(1 / R) - mp.pi * A / 2))
        return float(R * outer_to_inner)


def element_to_rectangle(a: float, b: float, c: float) -> float:
    """B-3: from a differential element to an a x b rectangle parallel to it at distance c,
    the element facing the rectangle, opposite one of its corners."""
    with mp.workdps(DIGITS):
        A, B = mp.mpf(a) / c, mp.mpf(b) / c
        value = 1 / (2 * mp.pi) * (
            A / mp.sqrt(1 + A ** 2) * mp.atan(B / mp.sqrt(1 + A ** 2))
            + B / mp.sqrt(1 + B ** 2) * mp.atan(A / mp.sqrt(1 + B ** 2)))
        return float(value)


def inside_sphere(area_to: float, radius: float) -> float:
    """From anything on the inside of a sphere to a piece of it of area ``area_to``."""
    with mp.workdps(DIGITS):
        return float(mp.mpf(area_to) / (4 * mp.pi * mp.mpf(radius) ** 2))


def rectilinear_polygons(poly_i, poly_j) -> float:
    """A_i F_ij between two planar polygons whose edges are pairwise parallel or perpendicular
    (axis-aligned rectangles in parallel or perpendicular planes, at any offsets), each wholly
    in front of the other: Sparrow's contour integral done in closed form.

    Only parallel edges contribute (e . f = 0 otherwise), and for two parallel segments the
    double integral of ln r is elementary: with u the offset along them and h their distance,
    d^2 H / du^2 = ln sqrt(u^2 + h^2) for H(u) = (u^2 - h^2)/4 ln(u^2 + h^2) - 3u^2/4
    + h u atan(u / h). Evaluated with mpmath, so the terms' cancellation costs no digits.

    Parameters
    ----------
    poly_i, poly_j : (k, 3) float, counter-clockwise seen from the side each faces
    """
    with mp.workdps(DIGITS):
        P = [[mp.mpf(float(c)) for c in p] for p in poly_i]
        Q = [[mp.mpf(float(c)) for c in q] for q in poly_j]
        total = mp.mpf(0)
        for a in range(len(P)):
            e = [P[(a + 1) % len(P)][k] - P[a][k] for k in range(3)]
            L1 = mp.sqrt(sum(x * x for x in e))
            for b in range(len(Q)):
                f = [Q[(b + 1) % len(Q)][k] - Q[b][k] for k in range(3)]
                L2 = mp.sqrt(sum(x * x for x in f))
                if L1 == 0 or L2 == 0:
                    continue
                cos = sum(x * y for x, y in zip(e, f)) / (L1 * L2)
                if abs(cos) < mp.mpf("1e-20"):
                    continue
                if abs(abs(cos) - 1) > mp.mpf("1e-12"):
                    raise FormFactorError("rectilinear_polygons: edges must be parallel or perpendicular")
                sigma = 1 if cos > 0 else -1
                u = [x / L1 for x in e]
                w = [P[a][k] - Q[b][k] for k in range(3)]
                c = sum(x * y for x, y in zip(w, u))
                h = mp.sqrt(max(sum(x * x for x in w) - c * c, mp.mpf(0)))

                def H(x):
                    r2 = x * x + h * h
                    value = -3 * x * x / 4
                    if r2 > 0:
                        value += (x * x - h * h) / 4 * mp.log(r2)
                    if h > 0:
                        value += h * x * mp.atan(x / h)
                    return value

                s1, s2 = c, c + L1
                t1, t2 = (mp.mpf(0), L2) if sigma > 0 else (-L2, mp.mpf(0))
                total += sigma * (H(s2 - t1) - H(s1 - t1) - H(s2 - t2) + H(s1 - t2))
        return float(total / (2 * mp.pi))


def squares_shaded_midway(distance: float, shade: float) -> float:
    """Between unit squares directly opposite at ``distance``, with an opaque square of side
    ``shade`` centred midway between them, parallel to both.

    No catalogue entry; reduced to a double integral evaluated here. With u = q - p (the
    offset between the two points, in the squares' plane) and w = (p + q) / 2 (where the
    segment crosses the midplane), dp dq = du dw. For a given u the points w of the square
    pairs form the box of sides 1 - |u_x| and 1 - |u_y| centred on the squares' centre; the
    ones that cross the shade, the same box cut to sides of at most ``shade``. So

        F = int_{[-1, 1]^2} K(u) [(1 - |u_x|)(1 - |u_y|)
                                  - min(1 - |u_x|, s) min(1 - |u_y|, s)] du,
        K(u) = c^2 / (pi (|u|^2 + c^2)^2),

    which without the second term is C-11 (tested).
    """
    if not 0 <= shade <= 1 or distance <= 0:
        raise FormFactorError(f"shade is {shade!r} and distance {distance!r}: give a shade "
                              "from 0 to 1 and a distance above 0")
    with mp.workdps(20):
        c, s = mp.mpf(distance), mp.mpf(shade)

        def integrand(x, y):
            kernel = c ** 2 / (mp.pi * (x ** 2 + y ** 2 + c ** 2) ** 2)
            return kernel * ((1 - x) * (1 - y) - min(1 - x, s) * min(1 - y, s))

        edges = [0, 1 - s, 1] if 0 < s < 1 else [0, 1]     # the integrand's kinks
        return float(4 * mp.quad(integrand, edges, edges))   # four quadrants alike
