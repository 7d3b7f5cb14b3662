"""Field evaluation on NumPy arrays: values against the analytic field, interval
bounds enclosing samples, gradients against finite differences, array layouts and
bad arrays."""
import numpy as np
import pytest

import fieldvol
from conftest import SPHERE

RNG = np.random.default_rng(17)


@pytest.fixture(scope="module")
def scene():
    return fieldvol.Scene.parse(SPHERE)


def test_values_match_the_analytic_sphere(scene):
    p = RNG.uniform(-1, 1, size=(10000, 3))
    d = scene.field("D").values(p)
    assert d.shape == (10000,) and d.dtype == np.float32
    expected = np.linalg.norm(p.astype(np.float32), axis=1) - 0.5
    np.testing.assert_allclose(d, expected, atol=2e-6)
    o = scene.object("ball").field("opacity")(p)
    r = np.linalg.norm(p, axis=1)
    np.testing.assert_allclose(o, np.where(r < 0.5, 0.6 * (1 - r / 0.5), 0), atol=2e-6)


def test_attributes_set_and_default(scene):
    ball = scene.object("ball")
    p = RNG.uniform(-0.4, 0.4, size=(100, 3))
    np.testing.assert_allclose(ball.field("heat")(p), 2 * p[:, 0] + p[:, 1], atol=1e-6)
    np.testing.assert_array_equal(ball.field("blue")(p), np.ones(100, np.float32))  # unset: 1
    many = ball.evaluate(p, ["red", "green", "heat"])
    assert many.shape == (100, 3)
    np.testing.assert_array_equal(many[:, 0], ball.field("red")(p))
    np.testing.assert_array_equal(many[:, 1], np.full(100, 0.25, np.float32))
    np.testing.assert_array_equal(many[:, 2], ball.field("heat")(p))


def test_layouts_give_the_same_values(scene):
    f = scene.field("D")
    p = RNG.uniform(-1, 1, size=(3000, 3))
    ref = f(p)
    np.testing.assert_array_equal(f(p.astype(np.float32)), ref)
    np.testing.assert_array_equal(f(np.asfortranarray(p)), ref)
    wide = np.zeros((3000, 6))
    wide[:, ::2] = p
    np.testing.assert_array_equal(f(wide[:, ::2]), ref)  # strided view, read in place
    np.testing.assert_array_equal(f(p.tolist()), ref)    # a list is converted once
    assert f(np.zeros((0, 3))).shape == (0,)


def test_bounds_enclose_samples_on_random_boxes(scene):
    fields = [scene.field("D"), scene.object("ball").field("opacity"),
              scene.object("ball").field("red"), fieldvol.Scene.load(
                  __import__("conftest").SRC / "data/scenes/fig1a.cvg").field("F")]
    centre = RNG.uniform(-0.7, 0.7, size=(200, 3))
    half = RNG.uniform(0.001, 0.3, size=(200, 3))
    lo, hi = centre - half, centre + half
    for f in fields:
        blo, bhi = f.bounds(lo, hi)
        assert blo.shape == bhi.shape == (200,) and blo.dtype == np.float64
        assert np.all(blo <= bhi)
        t = RNG.uniform(size=(200, 50, 3))
        pts = (lo[:, None, :] + t * (hi - lo)[:, None, :]).reshape(-1, 3)
        v = f(pts).reshape(200, 50).astype(np.float64)
        slack = 1e-5 * (1 + np.abs(v))  # float32 samples against double bounds
        assert np.all(v >= blo[:, None] - slack), f.name
        assert np.all(v <= bhi[:, None] + slack), f.name


def test_gradients_against_finite_differences(scene):
    f = scene.object("ball").field("heat")
    p = RNG.uniform(-0.4, 0.4, size=(500, 3))
    v, g = f.gradient(p)
    assert v.shape == (500,) and g.shape == (500, 3)
    np.testing.assert_array_equal(v, f(p))
    np.testing.assert_allclose(g, np.tile([2.0, 1.0, 0.0], (500, 1)), atol=1e-6)
    # a curved field: D = |p| - r, central differences in double around float points
    d = scene.field("D")
    p = RNG.uniform(0.1, 0.6, size=(500, 3))
    _, g = d.gradient(p)
    h = 1e-3
    fd = np.stack([(d(p + h * e) - d(p - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(g, fd, atol=2e-3)
    np.testing.assert_allclose(g, p / np.linalg.norm(p, axis=1)[:, None], atol=1e-5)


def test_big_batch_is_parallel_and_equal(scene):
    f = scene.field("D")
    p = RNG.uniform(-1, 1, size=(200000, 3)).astype(np.float32)
    whole = f(p)
    parts = np.concatenate([f(p[i:i + 1000]) for i in range(0, len(p), 1000)])
    np.testing.assert_array_equal(whole, parts)


def test_bad_arrays(scene):
    f = scene.field("D")
    with pytest.raises(ValueError, match=r"\(N, 3\).*shape \(4, 2\)"):
        f(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        f(np.zeros(3))
    with pytest.raises(TypeError, match="real numbers.*complex"):
        f(np.zeros((4, 3), complex))
    with pytest.raises(TypeError):
        f("points")
    with pytest.raises(ValueError, match="as many boxes"):
        f.bounds(np.zeros((3, 3)), np.ones((2, 3)))
    with pytest.raises(ValueError, match="box 1: lo must be <= hi"):
        f.bounds(np.zeros((2, 3)), np.array([[1, 1, 1], [1, -1, 1]]))
    with pytest.raises(ValueError, match="at least one"):
        scene.root.evaluate(np.zeros((1, 3)), [])
