"""Closed-form view factors from Howell's catalogue, evaluated in 40-digit arithmetic.

The references the methods are judged against. The formulas cancel badly at the extremes
(plates far apart, thin strips), so they are evaluated with mpmath and rounded to float
once, at the end. Catalogue numbers: J. R. Howell, *A Catalog of Radiation Heat Transfer
Configuration Factors* (3rd ed.).
"""
from __future__ import annotations

import mpmath as mp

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
