"""gravity() against the closed forms: a homogeneous sphere (GM/r^2 outside, linear inside) and
the linear interior field of a triaxial ellipsoid."""
import numpy as np
import pytest

import rubblequake

G = 6.67430e-11


def test_sphere_outside_and_inside():
    radius, rho = 100.0, 2000.0
    mass = 4.0 / 3.0 * np.pi * radius**3 * rho
    rng = np.random.default_rng(1)
    d = rng.normal(size=(20, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    outside = d * rng.uniform(110.0, 1000.0, size=(20, 1))
    inside = d * rng.uniform(1.0, 95.0, size=(20, 1))
    g = rubblequake.gravity(outside, axes=(200.0, 200.0, 200.0), density=rho)
    r = np.linalg.norm(outside, axis=1)
    np.testing.assert_allclose(g.g, -G * mass * outside / r[:, None] ** 3, rtol=1e-10)
    np.testing.assert_allclose(g.potential, G * mass / r, rtol=1e-10)
    gi = rubblequake.gravity(inside, axes=(200.0, 200.0, 200.0), density=rho)
    np.testing.assert_allclose(gi.g, -4.0 / 3.0 * np.pi * G * rho * inside, rtol=1e-10, atol=1e-18)


def test_ellipsoid_interior_is_linear_and_spin_adds_the_centrifugal_part():
    axes = (535.0, 294.0, 209.0)
    x = np.array([[20.0, -10.0, 5.0], [50.0, 25.0, -15.0]])  # 2 x is still inside
    g1 = rubblequake.gravity(x, axes=axes)
    g2 = rubblequake.gravity(2 * x, axes=axes)
    np.testing.assert_allclose(g2.g, 2 * g1.g, rtol=1e-10)
    # per axis: g_i = -c_i x_i with the same c_i at both points
    np.testing.assert_allclose(g1.g[0] / x[0], g1.g[1] / x[1], rtol=1e-10)
    period = 12.132 * 3600.0
    s = rubblequake.gravity(x[0], axes=axes, spin_period=period)
    w2 = (2 * np.pi / period) ** 2
    np.testing.assert_allclose(s.g_centrifugal, [w2 * 20.0, -w2 * 10.0, 0.0], rtol=1e-12)
    np.testing.assert_allclose(s.g_effective, s.g + s.g_centrifugal, rtol=1e-15)
    np.testing.assert_array_equal(rubblequake.gravity(x[0], axes=axes).g_centrifugal, [0.0, 0.0, 0.0])


def test_gravity_bad_input():
    with pytest.raises(ValueError, match="density"):
        rubblequake.gravity([0.0, 0.0, 300.0], density=-1.0)
    with pytest.raises(ValueError):
        rubblequake.gravity(np.zeros((4, 2)))
