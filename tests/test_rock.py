"""The regenerative bit law (dsfem.laws.rock; docs/theory/regenerative_bit.md): closed forms of
steady drilling, the delayed depth of cut the profile returns, tangents against finite
differences, bit bounce and the profile's bounds, and that rejected evaluations leave no trace.

The stand-alone driver below is a fixed-step loop over a lumped 2-DOF bit (axial mass on a hook
load, torsional inertia on a spring turned at Ω): a test harness, not an integrator of dsfem."""

import math

import numpy as np
import pytest

from dsfem.errors import InputError
from dsfem.laws import rock as R

PDC = {"blades": 4, "radius": 0.108, "intrinsic_specific_energy": 60e6, "cutting_ratio": 0.6,
       "contact_strength": 60e6, "wear_flat_length": 1e-3, "friction": 0.6, "geometry": 1.0}
N, A, EPS, ZETA, SIGMA, L, MU, GAMMA = PDC.values()


def evaluate(U, Phi, Udot, Phidot, profile, params):
    out = np.zeros(R.N_OUT)
    R.rock_forces(U, Phi, Udot, Phidot, profile, params, out)
    return out


@pytest.mark.parametrize("rop_m_per_h,rpm", [(5.0, 60.0), (20.0, 120.0), (60.0, 200.0)])
def test_steady_drilling_gives_the_closed_forms(rop_m_per_h, rpm):
    V, omega = rop_m_per_h / 3600, rpm * 2 * math.pi / 60
    params = R.pack_rock(PDC)
    phi = 1.2345  # anywhere in the sector, between nodes
    prof = R.steady_profile(N, V, omega, phi=phi, u=3.0, cells=64)
    out = evaluate(3.0, phi, V, omega, prof, params)
    d = 2 * math.pi * V / omega
    w_f = SIGMA * A * L
    assert out[R.O_DEPTH] == pytest.approx(d, rel=1e-12)
    assert out[R.O_W] == pytest.approx(ZETA * EPS * A * d + w_f, rel=1e-12)
    assert out[R.O_T] == pytest.approx(0.5 * EPS * A**2 * d + 0.5 * MU * GAMMA * A * w_f, rel=1e-12)
    # tangents of steady drilling: ∂d/∂U = n, ∂d/∂Φ = −n V/Ω (the surface slope dU/dΦ = V/Ω)
    assert out[R.O_DW_DU] == pytest.approx(ZETA * EPS * A * N, rel=1e-12)
    assert out[R.O_DT_DU] == pytest.approx(0.5 * EPS * A**2 * N, rel=1e-12)
    assert out[R.O_DW_DPHI] == pytest.approx(-ZETA * EPS * A * N * V / omega, rel=1e-9)
    assert out[R.O_DT_DPHI] == pytest.approx(-0.5 * EPS * A**2 * N * V / omega, rel=1e-9)
    assert out[R.O_STATE] == R.STATE_FORWARD


def _march(U_of_t, omega, dt, steps, cells, check=None, params=None):
    """Constant speed Φ = Ω t, prescribed U(t), committing every step; check(t, out) each step."""
    params = R.pack_rock(PDC) if params is None else params
    prof = R.new_profile(N, cells, phi=0.0, u=U_of_t(0.0) - 1.0)  # a surface far below: d = 0 first
    for k in range(1, steps + 1):
        t = k * dt
        out = evaluate(U_of_t(t), omega * t, 0.0, omega, prof, params)
        if check is not None:
            check(t, out)
        R.commit(U_of_t(t), omega * t, prof, params)
    return prof


def test_profile_returns_the_delayed_position_exactly_at_constant_speed():
    """At constant Ω with the step landing on the cell nodes, d = n (U(t) − U(t − 2π/(nΩ)))
    to round-off for any axial motion U(t) (here a drift plus two sines)."""
    omega, cells = 12.0, 50
    t_n = 2 * math.pi / (N * omega)
    dt = t_n / cells

    def U(t):
        return 0.01 * t + 2e-4 * math.sin(9.0 * t) + 5e-5 * math.cos(31.0 * t)

    errors = []

    def check(t, out):
        if t > 1.5 * t_n:  # the first sector cuts the flat initial surface
            expected = N * max(U(t) - U(t - t_n), 0.0)
            errors.append(abs(out[R.O_DEPTH] - expected))

    _march(U, omega, dt, 10 * cells, cells, check)
    assert len(errors) > 8 * cells and max(errors) < 1e-12


def test_profile_between_nodes_converges_with_the_cells():
    """Off the nodes the surface is interpolated linearly: the error in d falls as h² (the steps,
    unrelated to the nodes, are small enough that the commit's linear-in-Φ crossing is exact to
    well below the interpolation error)."""
    omega = 12.0
    t_n = 2 * math.pi / (N * omega)

    def U(t):
        return 0.01 * t + 2e-4 * math.sin(9.0 * t)

    worst = []
    for cells in (16, 32, 64):
        errors = []

        def check(t, out):
            if t > 1.5 * t_n:
                errors.append(abs(out[R.O_DEPTH] - N * (U(t) - U(t - t_n))))

        _march(U, omega, t_n / 1999.3, 6000, cells, check)
        worst.append(max(errors))
    assert worst[0] / worst[1] == pytest.approx(4.0, rel=0.25) and worst[1] / worst[2] == pytest.approx(4.0, rel=0.25), worst


def test_tangents_match_finite_differences():
    omega = 12.0
    t_n = 2 * math.pi / (N * omega)
    params = R.pack_rock(PDC)
    prof = _march(lambda t: 0.01 * t + 2e-4 * math.sin(9.0 * t), omega, t_n / 37.3, 300, 64)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        U = prof[R.H_U] + rng.uniform(-1e-5, 2e-4)
        Phi = prof[R.H_PHI] + rng.uniform(-0.01, 0.05)
        out = evaluate(U, Phi, 0.01, omega, prof, params)
        if out[R.O_DEPTH] <= 0:
            continue
        h = 2 * math.pi / (N * 64)
        for col, (dU, dPhi) in ((R.O_DW_DU, (1e-9, 0)), (R.O_DT_DU, (1e-9, 0)),
                                (R.O_DW_DPHI, (0, 1e-3 * h)), (R.O_DT_DPHI, (0, 1e-3 * h))):
            force = R.O_W if col in (R.O_DW_DU, R.O_DW_DPHI) else R.O_T
            step = dU or dPhi
            plus = evaluate(U + dU, Phi + dPhi, 0.01, omega, prof, params)[force]
            minus = evaluate(U - dU, Phi - dPhi, 0.01, omega, prof, params)[force]
            fd = (plus - minus) / (2 * step)
            # central differences inside one cell are exact for a linear interpolant (round-off)
            w = (Phi % (2 * math.pi / N)) / h % 1.0
            if 1e-2 < w < 1 - 1e-2 or dU:
                assert out[col] == pytest.approx(fd, rel=1e-5, abs=1e-6 * abs(out[R.O_DW_DU])), (col, w)
                checked += 1
    assert checked > 80


def test_rejected_evaluations_leave_no_trace():
    omega = 12.0
    params = R.pack_rock(PDC)
    prof = R.steady_profile(N, 0.01, omega, phi=0.4, u=1.0, cells=32)
    before = prof.copy()
    rng = np.random.default_rng(0)
    for _ in range(200):  # trial states of rejected steps: far ahead, behind, off the rock
        evaluate(1.0 + rng.normal(0, 1e-3), 0.4 + rng.normal(0, 0.5), rng.normal(), rng.normal(10, 5),
                 prof, params)
    assert np.array_equal(prof, before)
    # and a march with a rejected trial before every accepted step equals one without
    a, b = prof.copy(), prof.copy()
    for k in range(1, 300):
        t = k * 1e-3
        state = (1.0 + 0.01 * t + 1e-4 * math.sin(30 * t), 0.4 + omega * t)
        evaluate(state[0] + 5e-4, state[1] + 0.3, 0.0, omega, b, params)
        R.commit(*state, a, params)
        R.commit(*state, b, params)
    assert np.array_equal(a, b)


def test_stuck_bit_keeps_the_profile_bounded_and_its_torque_set_valued():
    omega = 12.0
    params = R.pack_rock(PDC)
    prof = R.steady_profile(N, 0.01, omega, phi=0.4, u=1.0, cells=32)
    size = prof.size
    surface = prof[R.N_HEADER:].copy()
    for k in range(1, 100001):  # 100 s stuck while the string pushes the bit down a little
        R.commit(1.0 + 1e-9 * k, 0.4, prof, params)
    assert prof.size == size and np.array_equal(prof[R.N_HEADER:], surface)
    out = evaluate(prof[R.H_U], 0.4, 0.0, 0.0, prof, params)
    assert out[R.O_STATE] == R.STATE_STUCK
    t_f = 0.5 * MU * GAMMA * A * SIGMA * A * L
    assert out[R.O_TORQUE_FORWARD] == pytest.approx(out[R.O_T_CUT] + t_f)
    assert out[R.O_TORQUE_BACKWARD] == pytest.approx(-t_f)
    assert R.torque_holds(out, 0.5 * out[R.O_TORQUE_FORWARD])
    assert not R.torque_holds(out, 1.01 * out[R.O_TORQUE_FORWARD])
    assert R.stuck_torque(out, 2 * out[R.O_TORQUE_FORWARD]) == out[R.O_TORQUE_FORWARD]
    # and the wear flats while the bit neither advances nor lifts: anything in [W_c, W_c + σ a l]
    assert out[R.O_WEIGHT_MAX] - out[R.O_WEIGHT_MIN] == pytest.approx(SIGMA * A * L)
    assert R.weight_holds(out, out[R.O_WEIGHT_MIN] + 1.0)


def test_wear_flats_release_while_lifting_and_blades_do_not_cut_backwards():
    omega = 12.0
    params = R.pack_rock(PDC)
    prof = R.steady_profile(N, 0.01, omega, phi=0.4, u=1.0, cells=32)
    lifting = evaluate(1.0, 0.4, -1e-3, omega, prof, params)
    assert lifting[R.O_W_FLAT] == 0 and lifting[R.O_T_FLAT] == 0 and lifting[R.O_W_CUT] > 0
    backward = evaluate(1.0, 0.4, 1e-3, -1.0, prof, params)
    assert backward[R.O_W_CUT] == 0 and backward[R.O_T] == pytest.approx(-0.5 * MU * GAMMA * A * SIGMA * A * L)
    off = evaluate(1.0 - 2e-3, 0.4, 1e-3, omega, prof, params)  # above the surface (V t_n = 1.3 mm)
    assert off[R.O_STATE] == R.STATE_OFF and off[R.O_W] == 0 and off[R.O_T] == 0


def _lumped_bit(duration, dt, hook_amplitude, cells=64):
    """Fixed-step (symplectic Euler) lumped bit: axial mass m under a hook load W0 (1 + a sin νt)
    and the rock; torsional inertia J on a spring k_t whose top turns at Ω, with the Karnopp-style
    stick of the law. Returns (times, U, d, profile history min/max checks)."""
    params = R.pack_rock(PDC)
    m, J, k_t, c_t, omega = 3000.0, 100.0, 1000.0, 200.0, 10.0
    V0 = 20 / 3600
    d0 = 2 * math.pi * V0 / omega
    W0 = ZETA * EPS * A * d0 + SIGMA * A * L
    prof = R.steady_profile(N, V0, omega, phi=0.0, u=0.0, cells=cells)
    T0 = 0.5 * EPS * A**2 * d0 + 0.5 * MU * GAMMA * A * SIGMA * A * L
    U, Ud, Phi, Pd = 0.0, V0, 0.0, omega
    top = T0 / k_t  # the spring's pre-twist at steady drilling
    out = np.zeros(R.N_OUT)
    deepest = U
    surface_hist = []
    depths, positions, stuck = [], [], 0
    for k in range(1, int(round(duration / dt)) + 1):
        t = k * dt
        R.rock_forces(U, Phi, Ud, Pd, prof, params, out)
        hook = W0 * (1 + hook_amplitude * math.sin(2 * math.pi * 1.5 * t))
        Ud += dt * (hook - out[R.O_W]) / m
        spring = k_t * (top + omega * t - Phi) + c_t * (omega - Pd)
        if out[R.O_STATE] == R.STATE_STUCK and R.torque_holds(out, spring):
            Pd = 0.0
            stuck += 1
        else:
            torque = out[R.O_T] if out[R.O_STATE] != R.STATE_STUCK else R.stuck_torque(out, spring)
            Pd = max(Pd + dt * (spring - torque) / J, 0.0) if out[R.O_STATE] != R.STATE_OFF else Pd + dt * spring / J
        U += dt * Ud
        Phi += dt * Pd
        R.commit(U, Phi, prof, params)
        deepest = max(deepest, U)
        surface_hist.append((prof[R.N_HEADER:R.N_HEADER + cells].max(), deepest))
        depths.append(out[R.O_DEPTH])
        positions.append(U)
    return np.array(depths), np.array(positions), np.array(surface_hist), stuck, prof


def test_bit_bounce_lifts_off_and_the_profile_never_rises_above_the_deepest_position():
    depths, positions, hist, _, prof = _lumped_bit(6.0, 2e-4, hook_amplitude=1.5)
    off = depths == 0
    assert 0.05 < off.mean() < 0.95, off.mean()  # off the rock for part of every cycle: bounce
    assert np.all(hist[:, 0] <= hist[:, 1] + 1e-15)  # s_j <= the deepest position reached
    # and the surface only ever deepens: committing again never raises a node
    cells = (prof.size - R.N_HEADER) // 2
    s = prof[R.N_HEADER:R.N_HEADER + cells].copy()
    R.commit(prof[R.H_U] - 1.0, prof[R.H_PHI] + 2 * math.pi, prof, R.pack_rock(PDC))
    assert np.all(prof[R.N_HEADER:R.N_HEADER + cells] >= s)


def test_steady_drilling_of_the_lumped_bit_stays_steady():
    # without hook oscillation the driver keeps the closed-form depth (a check of the harness)
    depths, positions, _, stuck, _ = _lumped_bit(0.5, 2e-4, hook_amplitude=0.0)
    d0 = 2 * math.pi * (20 / 3600) / 10.0
    assert stuck == 0 and np.max(np.abs(depths - d0)) < 1e-3 * d0


@pytest.mark.parametrize("bad,word", [({"blades": 0}, "blades"), ({"wear_flat_length": -1.0}, "wear_flat_length"),
                                      ({"radius": 0.0}, "radius"), ({"spokes": 3}, "spokes")])
def test_bad_parameters_are_one_line_errors(bad, word):
    with pytest.raises(InputError, match=word) as err:
        R.pack_rock({**PDC, **bad})
    assert "\n" not in str(err.value)


# ----------------------------------------------------------------------------- config

def _rock_config(**changes):
    from dsfem.model.config import config_from_dict, load_config

    from conftest import DAMPED

    d = load_config(DAMPED).to_dict()
    bit = {k: v for k, v in d["bit"].items() if k != "friction"}
    bit["rock"] = {"law": "rgd", **PDC}
    bit.update(changes.pop("bit", {}))
    top = {**d["top"], **changes.pop("top", {"feed": "rate"})}
    if "rop_m_per_h" not in bit and top.get("feed") == "rate":
        bit["rop_m_per_h"] = 20.0
    return config_from_dict({**d, "bit": bit, "top": top, **changes})


def test_rock_config_round_trips_and_packs():
    cfg = _rock_config()
    from dsfem.model.config import config_from_dict

    assert cfg.bit.rock.blades == 4 and cfg.top.feed == "rate" and cfg.bit.rop == pytest.approx(20 / 3600)
    assert config_from_dict(cfg.to_dict()) == cfg and "friction" not in cfg.to_dict()["bit"]
    assert list(R.pack_rock(cfg.bit.rock)[:8]) == list(PDC.values())


@pytest.mark.parametrize("changes,words", [
    ({"bit": {"friction": {"law": "paper"}}}, "bit.rock and bit.friction"),
    ({"bit": {"rock": {"law": "rgd", "blades": 0}}}, "bit.rock.blades = 0: must be an integer >= 1"),
    ({"bit": {"rock": {"law": "rgd", "wear_flat_length": -1e-3}}}, "bit.rock.wear_flat_length = -0.001: must be"),
    ({"bit": {"rock": {"law": "rgd", "contact_strength": -1.0}}}, "bit.rock.contact_strength"),
    ({"bit": {"rock": {"law": "bingham"}}}, 'bit.rock.law = "bingham"'),
    ({"top": {}}, "top.feed: required"),
    ({"top": {"feed": "weight"}, "bit": {"wob": 1000.0}}, "bit.wob = 1000.0: must be > the wear-flat force"),
    ({"top": {"feed": "weight"}, "bit": {"rop_m_per_h": 5.0}}, "bit.rop_m_per_h: not allowed"),
    ({"bit": {"axial": "fixed"}, "top": {}}, "bit.rop_m_per_h: required"),
    ({"bit": {"rop_m_per_h": -3.0}}, "bit.rop_m_per_h = -3.0: must be"),
    ({"top": {"feed": "push"}}, 'top.feed = "push": must be one of'),
])
def test_rock_config_errors_are_one_line(changes, words):
    from dsfem.errors import ConfigError

    with pytest.raises(ConfigError) as err:
        _rock_config(**changes)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_feed_and_rate_need_the_rock_table(paper):
    from dsfem.errors import ConfigError
    from dsfem.model.config import config_from_dict

    d = paper.config.to_dict()
    with pytest.raises(ConfigError, match="top.feed: only allowed with a .bit.rock. table"):
        config_from_dict({**d, "top": {**d["top"], "feed": "rate"}})
    with pytest.raises(ConfigError, match="bit.rop_m_per_h: only allowed"):
        config_from_dict({**d, "bit": {**d["bit"], "rop_m_per_h": 5.0}})


def test_the_velocity_weakening_maps_point_to_the_rock_maps_in_one_line():
    from dsfem.analysis.severity import SweepSettings, recommend, severity_sweep

    with pytest.raises(InputError, match=r"sweep: a \[bit.rock\] config .*rock_severity.rock_sweep"):
        severity_sweep(_rock_config(), [1e4], [100.0], "stiff", "unused", SweepSettings())
    with pytest.raises(InputError, match=r"recommend: a \[bit.rock\] config .*rock_severity.rock_recommend"):
        recommend(_rock_config(), ["stiff"], [1e4], [100.0], "unused", SweepSettings())


# ----------------------------------------------------------------------------- law vs linear theory

def _lumped_plant(m, k_a, c_a, J, k_t, c_t):
    """BitPlant of a lumped bit: an axial mass on a spring and dashpot to a top lowered at V, a
    torsional inertia on a spring and dashpot to a table turning at Ω."""
    from dsfem.analysis.delay_stability import BitPlant

    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1, 0], A[1, 1], A[3, 2], A[3, 3] = -k_a / m, -c_a / m, -k_t / J, -c_t / J
    B = np.zeros((4, 2))
    B[1, 0], B[3, 1] = 1 / m, 1 / J
    C = np.zeros((2, 4))
    C[0, 0] = C[1, 2] = 1.0
    return BitPlant(A=A.astype(complex), B=B.astype(complex), C=C.astype(complex), D=np.zeros((2, 2)),
                    axial=True, f_max_hz=math.inf)


def test_a_small_perturbation_grows_at_the_linear_growth_rate():
    """The law and its profile, stepped by a classical RK4 loop that evaluates rock_forces at
    every stage and commits once per step (the integrator contract of dsfem.laws.rock), against
    the linearised delay equation's least stable root (dsfem.analysis.delay_stability) for the
    same lumped 2-DOF bit: the perturbation grows at the linear rate and frequency."""
    from dsfem.analysis.delay_stability import delay_roots
    from dsfem.model.config import Rock

    m, k_a, c_a, J, k_t, c_t = 3000.0, 5e6, 6e5, 100.0, 1000.0, 20.0
    V, omega = 20 / 3600, 10.0
    rock = Rock(law="rgd", **PDC)
    roots = delay_roots(_lumped_plant(m, k_a, c_a, J, k_t, c_t), rock, V, omega, 32)
    growth, freq = roots[0].real, abs(roots[0].imag)
    assert 0.05 < growth < 0.2 and roots[2].real < -1.0, roots[:3]  # one dominant, unstable pair

    params = R.pack_rock(PDC)
    d0 = 2 * math.pi * V / omega
    W0 = ZETA * EPS * A * d0 + SIGMA * A * L
    T0 = 0.5 * EPS * A**2 * d0 + 0.5 * MU * GAMMA * A * SIGMA * A * L
    prof = R.steady_profile(N, V, omega, cells=256)
    out = np.zeros(R.N_OUT)

    def rhs(t, y):
        R.rock_forces(y[0], y[2], y[1], y[3], prof, params, out)
        assert out[R.O_STATE] == R.STATE_FORWARD  # stays cutting: the linear regime
        axial = k_a * (W0 / k_a + V * t - y[0]) + c_a * (V - y[1]) - out[R.O_W]
        torsion = k_t * (T0 / k_t + omega * t - y[2]) + c_t * (omega - y[3]) - out[R.O_T]
        return np.array([y[1], axial / m, y[3], torsion / J])

    dt, t, y = 1e-3, 0.0, np.array([0.0, V, 0.0, omega + 1e-3])
    times, twist = [], []
    for _ in range(30000):
        k1 = rhs(t, y)
        k2 = rhs(t + dt / 2, y + dt / 2 * k1)
        k3 = rhs(t + dt / 2, y + dt / 2 * k2)
        k4 = rhs(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        R.commit(y[0], y[2], prof, params)  # accepted: lower the surface where the blades passed
        times.append(t)
        twist.append(y[2] - omega * t)
    times, twist = np.array(times), np.array(twist)
    # peaks of the twist once the other roots (Re s < -1 /s) have died out, refined by parabolas
    k = np.nonzero((twist[1:-1] > twist[:-2]) & (twist[1:-1] >= twist[2:]) & (times[1:-1] > 8.0))[0] + 1
    a, b, c = twist[k - 1], twist[k], twist[k + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    peak_t, peak = times[k] + shift * dt, b - 0.25 * (a - c) * shift
    assert peak.max() < 0.01  # rad: d changes by about 1 % at most
    slope = np.polyfit(peak_t, np.log(peak), 1)[0]
    period = np.mean(np.diff(peak_t))
    assert slope == pytest.approx(growth, rel=1e-3), (slope, growth)  # measured: 4e-5
    assert 2 * math.pi / period == pytest.approx(freq, rel=1e-3)
