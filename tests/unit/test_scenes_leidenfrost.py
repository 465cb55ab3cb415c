"""Leidenfrost runs from (R, F, f): the wall-temperature feedback, the fixed-T_wall override, resume with
the feedback's state, the co-moving profiles, the oscillation spectrum and the sweep's thresholds."""
import math

import numpy as np
import pytest
import xarray as xr

from granular.analysis import leidenfrost_sweep as lsweep
from granular.analysis import oscillation as osc
from granular.engine.initial import NU_C
from granular.scenes import ParameterError, make_scene
from granular.scenes.runner import run_scene
from granular.scenes.wall_feedback import WallFeedback, bin_temperature

SMALL = dict(R=20, F=0.1414, f=0.433, r=0.992, N=300, bin_width=1.0, blocks=10)


def quiet(scene, **kw):
    return run_scene(scene, progress=False, **kw)


# ------------------------------------------------------------------ the controller alone
def _chunk_sums(rng, T_b, n_sub=10, disks=400):
    """Sub-block first-bin sums of Maxwellian 2D velocities at temperature T_b."""
    out = []
    for _ in range(n_sub):
        v = rng.normal(scale=math.sqrt(T_b), size=(disks, 2))
        out.append((disks, v[:, 0].sum(), v[:, 1].sum(), float((v * v).sum())))
    return out


def test_bin_temperature_is_unbiased_for_maxwellian_disks():
    rng = np.random.default_rng(3)
    T = [bin_temperature(*_chunk_sums(rng, 2.5, 1, 5)[0]) for _ in range(4000)]
    assert np.mean(T) == pytest.approx(2.5, rel=0.03)  # 5 disks: the plain mean would be 20% low
    assert math.isnan(bin_temperature(1, 0.1, 0.2, 0.3))


@pytest.mark.parametrize("beta", [0.9, 1.0, 1.7])
def test_controller_reaches_the_target_and_stops_changing(beta):
    # T_b = T_target (T_wall / T_star)^beta: the right wall T_star = 1/0.55 is 18% off the initial
    # guess 1/0.65; beta is the state's sensitivity (0.9 and 1.7 bracket the paper's cases)
    rng = np.random.default_rng(1)
    T_star = 1.0 / 0.55
    fb = WallFeedback(T_target=1.0, T_wall=1.0 / 0.65, tol=0.01)
    for chunk in range(10):
        fb.chunk_done(chunk, _chunk_sums(rng, (fb.T_wall / T_star) ** beta))
    assert fb.iterations >= 1 and fb.converged
    reached = (fb.T_wall / T_star) ** beta
    assert reached == pytest.approx(1.0, abs=max(0.01, 3 * fb.history[-1]["sigma"]))
    assert not fb.history[-1]["changed"]  # never after the last chunk
    assert not any(h["changed"] for h in fb.history[:2])  # the transient does not steer the wall
    restored = WallFeedback.from_state(fb.state())
    assert restored.state() == fb.state()


def test_controller_leaves_a_wall_that_is_already_right():
    rng = np.random.default_rng(2)
    fb = WallFeedback(T_target=1.0, T_wall=1.0 / 0.7, tol=0.01)
    for chunk in range(10):
        fb.chunk_done(chunk, _chunk_sums(rng, 0.7 * fb.T_wall, disks=4000))
    assert fb.iterations == 0 and fb.T_wall == 1.0 / 0.7


# ------------------------------------------------------------------ the scene
def test_feedback_converges_to_the_requested_F_on_a_short_run():
    # start from twice the wall temperature the state needs: without the feedback F would be ~50% low
    sc = make_scene("leidenfrost", equilibrate=1500, collisions=800, samples=100, probe_samples=200,
                    T_wall_start=3.0, **SMALL)
    ds = quiet(sc)
    a = ds.attrs
    assert a["wall_feedback"] == 1 and a["feedback_iterations"] >= 1 and a["T_wall"] < 0.6 * a["T_wall_initial"]
    F, F_err = float(ds.F), float(ds.F_err)
    sigma = math.hypot(F_err, a["F_equilibration_err"])
    assert abs(F / 0.1414 - 1) < max(0.01, 3 * sigma / 0.1414), (F, F_err, a["F_equilibration_err"])
    # the last chunk's pooled estimate (it may not change the wall any more) lies near the request
    assert abs(a["F_equilibration"] / 0.1414 - 1) <= max(0.01, 3 * a["F_equilibration_err"] / 0.1414)
    assert ds.feedback_T_wall.dims == ("chunk",) and ds.feedback_T_wall.size == 10
    assert a["F_target"] == 0.1414 and a["g"] == pytest.approx(0.1414 / a["Ly"])  # default g: T_b = 1


def test_fixed_wall_temperature_overrides_the_feedback():
    ds = quiet(make_scene("leidenfrost", T_wall=1.3, equilibrate=100, collisions=100, samples=5, **SMALL))
    assert ds.attrs["wall_feedback"] == 0 and ds.attrs["T_wall"] == 1.3 and "feedback_T_wall" not in ds
    assert ds.attrs["F_target"] == 0.1414 and np.isfinite(float(ds.F))
    H = math.sqrt(20 / 0.008)
    assert ds.attrs["Ly"] == pytest.approx(H) and float(ds.f) == pytest.approx(0.433)
    assert ds.attrs["Lx"] == pytest.approx(300 * math.pi / 4 / (0.433 * NU_C * H))


def test_box_from_aspect_ratio_instead_of_N():
    sc = make_scene("leidenfrost", R=360, F=0.1414, f=0.433, r=0.992, aspect=3.0)
    assert sc.p["N"] == 7500 and sc.Ly / sc.Lx == pytest.approx(3.0, rel=1e-3)


@pytest.mark.parametrize("params, word", [
    (dict(R=20, F=0.1, r=0.99), "f"), (dict(R=20, f=0.4, F=0.1, r=0.99, nu=0.3), "nu="),
    (dict(R=20, f=1.2, F=0.1, r=0.99), "f="), (dict(R=20, f=0.4, r=0.99, g=0.1), "T_wall"),
    (dict(R=20, f=0.4, F=0.1, r=1.0), "r="), (dict(R=20, f=0.4, F=0.1, r=0.99, N=300, aspect=9.0), "aspect="),
    (dict(R=20, f=0.4, F=0.1, r=0.99, T_wall=1.0, T_wall_start=2.0), "T_wall_start"),
    (dict(R=20, f=0.4, F=-0.1, r=0.99), "F="),
])
def test_bad_leidenfrost_input_is_named(params, word):
    with pytest.raises(ParameterError, match=word):
        make_scene("leidenfrost", **params)


def test_resume_with_the_feedback_is_bit_identical(tmp_path):
    kw = dict(equilibrate=400, collisions=100, samples=4, probe_samples=40, T_wall_start=3.0, **SMALL)
    ref = quiet(make_scene("leidenfrost", **kw))
    assert ref.attrs["feedback_iterations"] >= 1  # the wall changed before the first interruption
    out = str(tmp_path / "run.nc")
    for stop in (4, 9):  # during equilibration (after a change), then during the measurement
        with pytest.raises(KeyboardInterrupt):
            quiet(make_scene("leidenfrost", **kw), out=out, abort_after_steps=stop)
    quiet(make_scene("leidenfrost", **kw), out=out)
    got = xr.open_dataset(out)
    for name in ref.data_vars:
        np.testing.assert_array_equal(got[name].values, ref[name].values, err_msg=name)
    assert got.attrs["T_wall"] == ref.attrs["T_wall"] and got.attrs["collisions"] == ref.attrs["collisions"]


# ------------------------------------------------------------------ co-moving frame
class _Slab:
    """A rigid slab of disks floating at a height that oscillates: what the scene's sampling sees."""

    def __init__(self, Lx, Ly, n, rng):
        self.Lx, self.Ly = Lx, Ly
        self.x = rng.uniform(0, Lx, n)
        self.y0 = rng.uniform(0.0, 20.0, n)  # the slab: 20 d thick, uniform density, a sharp top
        self.vx = rng.normal(size=n)
        self.vy0 = rng.normal(size=n)
        self.vy0 -= self.vy0.mean()
        self.time = 0.0

    def place(self, t, height, velocity):
        self.time = t
        self.y = self.y0 + height
        self.vy = self.vy0 + velocity


def test_comoving_profile_of_an_oscillating_step_is_sharper_than_the_laboratory_one():
    rng = np.random.default_rng(5)
    sc = make_scene("leidenfrost", R=360, F=0.1414, f=0.433, r=0.992, N=3000, T_wall=1.0, bin_width=1.0,
                    blocks=8, samples=100)
    slab = _Slab(sc.Lx, sc.Ly, 3000, rng)
    n = 8 * 100
    # a Gaussian oscillation of the slab's height (rms 3 d, period ~ 40 samples): the time-averaged
    # laboratory profile is the step smeared by a Gaussian of the displacement's rms
    disp = _damped_oscillator(1 / 40.0, 0.05, 3.0, 1.0, n + 1, 7)
    vel = np.gradient(disp)
    slab.place(0.0, 100.0 + disp[0], vel[0])
    m = sc.start_measurement(slab, n)
    for k in range(1, n + 1):
        slab.place(float(k), 100.0 + disp[k], vel[k])
        sc.sample(slab, m, k)
    from granular.estimators.blocks import split_blocks
    v, _ = sc.finish(slab, m, split_blocks(n, 8))
    lab = osc.top_widths(v["y_edges"][1], v["n_block"][1])
    co = osc.top_widths(osc._edges_from_centres(v["y_co"][1]), v["n_co_block"][1])
    assert lab["w"] == pytest.approx(disp[1:].std(), rel=0.15)
    assert co["w"] < 0.25 * lab["w"]
    assert osc.explained_fraction(lab["w"], co["w"])[0] > 0.9
    # the top sits where the slab's top is on average, in both frames
    assert lab["y_top"] == pytest.approx(120.0 + disp[1:].mean(), abs=0.5)
    assert co["y_top"] == pytest.approx(lab["y_top"], abs=0.5)
    # temperatures: the lab frame sees the slab's velocity as heat, the co-moving frame does not
    inside_lab = v["T"][1][(v["y"][1] > 105) & (v["y"][1] < 115)]
    inside_co = v["T_co"][1][(v["y_co"][1] > 105) & (v["y_co"][1] < 115)]
    assert np.mean(inside_co) == pytest.approx(1.0, rel=0.05)
    assert np.mean(inside_lab) == pytest.approx(1.0 + 0.5 * vel[1:].var(), rel=0.05)


# ------------------------------------------------------------------ spectrum
def _damped_oscillator(f0, gamma, sigma, dt, n, seed):
    """AR(2) samples of a noise-driven damped oscillator (exact poles of the continuous one)."""
    w0 = 2 * math.pi * f0
    w1 = math.sqrt(w0 ** 2 - gamma ** 2 / 4)
    a1 = 2 * math.exp(-gamma * dt / 2) * math.cos(w1 * dt)
    a2 = -math.exp(-gamma * dt)
    e = np.random.default_rng(seed).normal(size=n).tolist()
    x = [0.0, 0.0]
    for k in range(2, n + 200):  # 200 steps to forget the start
        x.append(a1 * x[-1] + a2 * x[-2] + e[k % n])
    x = np.array(x[200:200 + n])
    return x * sigma / x.std()


def test_spectrum_fit_recovers_frequency_damping_and_amplitude():
    f0, gamma, sigma, dt = 0.01, 0.02, 3.0, 0.5
    x = _damped_oscillator(f0, gamma, sigma, dt, 80000, 1)
    out = osc.oscillation_summary(np.arange(x.size) * dt, x, 8, v=np.gradient(x, dt))
    assert abs(out["f0"] - f0) < 4 * out["f0_err"] + 0.01 * f0
    assert out["f_moment"] == pytest.approx(f0, rel=0.05)  # sqrt(<v^2>/<x^2>) / 2 pi, no fit
    assert abs(out["Q"] - 2 * math.pi * f0 / gamma) < 4 * out["Q_err"] + 0.1
    assert out["amplitude"] == pytest.approx(sigma, rel=0.1)
    assert out["f0_err"] > 0 and out["Q"] > 1 and out["resonance"]  # a resonance, not a drift
    assert abs(out["kurtosis"] - 3) < 4 * out["kurtosis_err"] + 0.1  # Gaussian excursions


def test_kurtosis_tells_a_limit_cycle_from_a_noisy_decaying_mode():
    t = np.arange(40000) * 0.5
    x = 3 * np.sin(2 * np.pi * 0.01 * t) + np.random.default_rng(6).normal(scale=0.1, size=t.size)
    out = osc.oscillation_summary(t, x, 8)
    assert out["kurtosis"] == pytest.approx(1.5, abs=0.05)  # a sine's arcsine law, not a Gaussian's 3
    assert abs(out["f_peak"] - 0.01) <= 2 * out["f_peak_err"]


def test_spectrum_of_white_noise_has_no_resonance():
    x = np.random.default_rng(4).normal(size=20000)
    out = osc.oscillation_summary(np.arange(x.size) * 1.0, x, 8)
    assert not out["resonance"]  # the fit runs to the band's edge or is overdamped
    assert abs(out["kurtosis"] - 3) < 4 * out["kurtosis_err"]


# ------------------------------------------------------------------ sweep thresholds
def test_threshold_bisection_finds_a_sign_change_inside_and_beyond_the_grid(monkeypatch):
    calls = []

    def fake(param, value, fixed):
        calls.append(value)
        return {"levitation": math.log(0.3 / value), "inversion": math.log(value / 0.004)}

    monkeypatch.setattr(lsweep, "_solve_at", fake)
    grid = np.geomspace(0.1, 1.0, 6)
    vals = [fake("F", g, {}) for g in grid]
    x, bracket, n = lsweep.threshold("F", {}, grid, vals, "levitation")
    assert x == pytest.approx(0.3, rel=3e-3) and bracket[0] < 0.3 < bracket[1]
    x, bracket, n = lsweep.threshold("F", {}, grid, vals, "inversion")  # below the grid, found by extension
    assert x == pytest.approx(0.004, rel=3e-3)
    x, bracket, n = lsweep.threshold("F", {}, grid, vals, "inversion", extend=())
    assert math.isnan(x) and bracket is None

    def failing_near(param, value, fixed):  # solves fail within 3% of the threshold
        return {"levitation": math.nan if abs(value / 0.3 - 1) < 0.03 else math.log(0.3 / value)}

    monkeypatch.setattr(lsweep, "_solve_at", failing_near)
    x, bracket, n = lsweep.threshold("F", {}, grid, vals, "levitation")
    assert bracket[0] <= 0.3 <= bracket[1] and bracket[1] / bracket[0] < 1.15 and x == pytest.approx(0.3, rel=0.07)
