"""The Xtion depth model (sim/xtion.py) on synthetic exact depth images, and its YAML."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from waiter_cli.config.scenario import CameraSetup, DepthNoise, Scenario, XtionNoise
from waiter_cli.sim.xtion import incidence, projector_shadow, xtion_depth

W, H = 320, 240
F = W / 2 / np.tan(1.01229 / 2)
RX = np.tile((np.arange(W) + 0.5 - W / 2) / F, (H, 1))
RY = np.repeat(((np.arange(H) + 0.5 - H / 2) / F)[:, None], W, axis=1)


def frontal(z: float) -> np.ndarray:
    return np.full((H, W), z)


def noisy(z, rng=0, **kw):
    return xtion_depth(z, RX, RY, F, XtionNoise(**kw), np.random.default_rng(rng))


# ---------------------------------------------------------------- configuration
def test_default_is_xtion_and_old_yaml_stays_valid():
    assert CameraSetup().noise.model == "xtion"
    old = CameraSetup.model_validate({"noise": {"model": "axial_quadratic", "sigma0": 0.0012, "k": 0.0019, "z0": 0.4}})
    assert isinstance(old.noise, DepthNoise) and old.noise.sigma0 == 0.0012
    no_model = CameraSetup.model_validate({"noise": {"sigma0": 0.002}})  # before xtion: axial_quadratic
    assert no_model.noise.model == "axial_quadratic"
    assert CameraSetup.model_validate({"noise": {"model": "none"}}).noise.model == "none"
    assert CameraSetup.model_validate({"noise": {"scale": 2}}).noise == XtionNoise(scale=2)
    # a variant switching model drops the keys it inherited from the base's other model
    s = Scenario.model_validate({"name": "s", "sensors": {"camera": {"noise": {
        "model": "axial_quadratic", "baseline": 0.075, "sigma0": 0.001}}}})
    assert s.sensors.camera.noise.sigma0 == 0.001


@pytest.mark.parametrize("noise, loc", [({"model": "kinect"}, ("noise", "model")),
                                        ({"model": "xtion", "scale": -1}, ("noise", "scale")),
                                        ({"model": "xtion", "baseline_m": 0.07}, ("noise", "baseline_m")),
                                        ({"model": "xtion", "min_range": 6.0}, ("noise",))])
def test_bad_noise_names_the_field(noise, loc):
    with pytest.raises(ValidationError) as exc:
        CameraSetup.model_validate({"noise": noise})
    assert exc.value.errors()[0]["loc"] == loc


# ---------------------------------------------------------------- the model
def test_disparity_is_quantised_to_an_eighth_pixel():
    z = np.tile(np.linspace(0.6, 3.0, W)[None, :], (H, 1))
    out = noisy(z, lateral_sigma_px=0.0, edge_dropout=0.0, grazing_deg=(89.0, 90.0))
    fb = 580.0 * 0.075
    levels = fb / out[np.isfinite(out)] * 8
    np.testing.assert_allclose(levels, np.round(levels), atol=1e-3)
    # the depth step is 2.85e-3 z^2 m (Khoshelham & Elberink 2012): ~2.9 mm at 1 m
    assert fb / (8 * fb / 1.0 - 1) * 8 - 1.0 == pytest.approx(2.87e-3, rel=0.02)


def test_axial_noise_grows_with_z_squared():
    kw = dict(lateral_sigma_px=0.0, edge_dropout=0.0, subpixel=10**6, disparity_sigma_px=0.07)
    s1 = np.nanstd(noisy(frontal(1.0), **kw))
    s2 = np.nanstd(noisy(frontal(2.0), **kw))
    assert s1 == pytest.approx(0.07 / (580 * 0.075), rel=0.05)  # z^2 sigma_d / (f b) = 1.6 mm at 1 m
    assert s2 / s1 == pytest.approx(4.0, rel=0.05)
    with_q = np.nanstd(noisy(frontal(2.0), lateral_sigma_px=0.0, edge_dropout=0.0))  # quantisation adds
    assert with_q > s2
    assert abs(np.nanmean(noisy(frontal(2.0), lateral_sigma_px=0.0, edge_dropout=0.0)) - 2.0) < 1e-3  # dithered


def test_projector_shadow_left_of_a_foreground_box():
    z = frontal(1.5)
    z[80:160, 120:200] = 0.8
    shadow = projector_shadow(z, F, 0.075)
    width = F * 0.075 * (1 / 0.8 - 1 / 1.5)  # px of background the box hides from the projector
    cols = np.flatnonzero(shadow[120])
    assert cols.min() == pytest.approx(120 - width, abs=1.5) and cols.max() == 119
    assert not shadow[:, 200:].any() and not shadow[:80].any() and not shadow[80:160, 120:200].any()
    out = noisy(z, rng=3)
    assert np.isnan(out[120, int(121 - width):119]).all()


def test_dropouts_at_depth_edges_and_grazing_angles():
    z = frontal(1.5)
    z[80:160, 120:200] = 0.8
    out = noisy(z, rng=1, shadow=False, lateral_sigma_px=0.0)
    ring = np.zeros((H, W), dtype=bool)
    ring[82:158, [119, 120, 199, 200]] = True  # both sides of the jump (edge_px 2 at 640 px: 1 here)
    assert 0.5 < np.isnan(out[ring]).mean() < 0.7  # edge_dropout 0.6
    assert np.isnan(out[20:60, 20:60]).mean() == 0.0  # flat background far from the edge
    # a plane turned 75 deg about the vertical: the incidence spans ~50-90 deg over the image;
    # dropouts follow the ramp 70 -> 85 deg (Nguyen et al. 2012)
    n = np.array([np.sin(np.radians(75.0)), 0.0, -np.cos(np.radians(75.0))])
    zp = -1.5 * np.cos(np.radians(75.0)) / (n[0] * RX + n[2])
    zp[(zp <= 0.5) | (zp > 4.5)] = np.nan
    th = np.degrees(incidence(zp, RX, RY, F))
    rays = np.stack([RX, RY, np.ones_like(RX)], axis=-1)
    exact = np.degrees(np.arccos(np.abs(rays @ n) / np.linalg.norm(rays, axis=-1)))
    assert np.nanmax(np.abs(th - exact)[np.isfinite(zp)]) < 1.0
    lost = np.isnan(noisy(zp, rng=2, shadow=False, edge_dropout=0.0, lateral_sigma_px=0.0))
    seen = np.isfinite(zp)
    assert lost[seen & (exact < 68)].mean() < 1e-3  # (a few at the 0.5 m range cut)
    assert lost[seen & (exact > 76) & (exact < 79)].mean() == pytest.approx((77.5 - 70) / 15, abs=0.1)
    assert lost[seen & (exact > 83.5)].mean() > 0.85


def test_range_limits_and_lateral_jitter():
    assert np.isnan(noisy(frontal(0.45))).all() and np.isnan(noisy(frontal(5.5))).all()
    # a vertical depth edge: where each row's edge lands jitters by ~sigma_L = 0.8 px (at 640 px)
    z = frontal(1.5)
    z[:, 160:] = 1.2
    out = noisy(z, rng=4, shadow=False, edge_dropout=0.0, lateral_sigma_px=1.6)  # 0.8 px here
    near = (out < 1.35)[:, 150:170]
    jitter = near.sum(axis=1)
    assert 0.4 < np.std(jitter) < 1.6 and abs(np.mean(jitter) - 10) < 1


def test_seeded_and_a_fixed_number_of_draws():
    z = frontal(1.0)
    z[50:100, 50:100] = 0.7
    a, b = noisy(z, rng=7), noisy(z, rng=7)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, noisy(z, rng=8), equal_nan=True)
    # the stream moves by the same amount whatever the scene shows
    r1, r2 = np.random.default_rng(9), np.random.default_rng(9)
    xtion_depth(z, RX, RY, F, XtionNoise(), r1)
    xtion_depth(frontal(2.0), RX, RY, F, XtionNoise(), r2)
    assert r1.random() == r2.random()


def test_edge_band_is_in_sensor_pixels_at_any_resolution():
    """At 80 x 60 a render pixel covers 8 sensor pixels: the 2-px band is a quarter of the
    pixel next to the step, so it drops with 0.6 / 4, not 0.6."""
    w, h = 80, 60
    f = w / 2 / np.tan(1.01229 / 2)
    rx = np.tile((np.arange(w) + 0.5 - w / 2) / f, (h, 1))
    ry = np.repeat(((np.arange(h) + 0.5 - h / 2) / f)[:, None], w, axis=1)
    z = np.full((h, w), 1.5)
    z[:, 40:] = 0.8
    lost = [np.isnan(xtion_depth(z, rx, ry, f, XtionNoise(shadow=False, lateral_sigma_px=0.0),
                                 np.random.default_rng(i)))[:, [39, 40]].mean() for i in range(20)]
    assert np.mean(lost) == pytest.approx(0.15, abs=0.04)
