"""Unsteady verification of the bem plugin: Theodorsen's function, Pitt-Peters time constant,
zero-perturbation consistency of the time marching."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import hankel2

from rotorstab.airfoil import load_polar, parse_polar
from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.rotor import Rotor
from rotorstab.section_frame import UndeformedSections, section_frame
from rotorstab_bem.blade_geometry import frame_arrays
from rotorstab_bem.blade_loads import N_AUX, blade_loads
from rotorstab_bem.plugin import BEMAerodynamics
from rotorstab_bem.polar_lookup import coefficients, polar_arrays
from rotorstab_bem.section_unsteady import theodorsen_jones

TWO_PI = 2 * np.pi
LINEAR_POLAR = "\n".join(
    f"{a} {TWO_PI * np.radians(a) if abs(a) <= 20 else 0.0:.15g} 0 0" for a in (-180.0, -20.0, 20.0, 180.0))


def theodorsen_exact(k):
    """C(k) = H1(k) / (H1(k) + i H0(k)), Hankel functions of the second kind (Theodorsen 1935)."""
    return hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))


def march_section(k, x_pa, pitch_amp, plunge_amp, speed=50.0, chord=0.2, rho=1.2, unsteady=True):
    """Harmonic pitch and plunge of a 2-D section through the plugin's kernel.

    The section translates at ``speed`` towards +y in still air (rotor speed 0), which is a 2-D
    airfoil in a free stream; pitch theta(t) about the pitch axis (nose up) and plunge u_z(t) (up).
    Returns the complex amplitudes of the lift (f_z, N/m) and of the pitching moment (N m/m).
    """
    p = polar_arrays(parse_polar(LINEAR_POLAR))
    b = chord / 2
    omega = k * speed / b
    period = TWO_PI / omega
    n_per = 200
    dt = period / n_per
    # run until the slowest Wagner state (rate b1 2V/c = 0.0455 V/b) has decayed by e^-12
    n_cycles = int(np.ceil(12.0 / (0.0455 * speed / b) / period)) + 2
    shape = (1, 1, 3)
    disp, rot, vel, angvel, acc, angacc = (np.zeros(shape) for _ in range(6))
    force, moment, aux = np.zeros(shape), np.zeros(shape), np.zeros((1, 1, N_AUX))
    states, a34 = np.zeros((1, 1, 2)), np.zeros((1, 1))
    zero = np.zeros((1, 1))
    vel[0, 0, 1] = speed
    # one section at rest in the hub frame: span x, chord y, normal z
    section = UndeformedSections(np.array([1.0]), np.array([[1.0, 0.0, 0.0]]), np.eye(3)[None], np.eye(3),
                                 np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    args = (np.array([chord]), x_pa, np.zeros(1), zero, zero)
    tail = (rho, 1.5e-5, 340.0, False, unsteady, True)
    lift, mom, times = [], [], []
    for i in range(n_cycles * n_per + 1):
        t = i * dt
        e = np.exp(1j * omega * t)
        rot[0, 0, 0] = (pitch_amp * e).imag
        angvel[0, 0, 0] = (1j * omega * pitch_amp * e).imag
        angacc[0, 0, 0] = (-(omega**2) * pitch_amp * e).imag
        disp[0, 0, 2] = (plunge_amp * e).imag
        vel[0, 0, 2] = (1j * omega * plunge_amp * e).imag
        acc[0, 0, 2] = (-(omega**2) * plunge_amp * e).imag
        frame = section_frame(SectionMotion(disp, rot, vel, angvel, acc, angacc), section, 0.0)
        blade_loads(*args, *frame_arrays(frame), *tail, 0 if i == 0 else 1, True, dt,
                    states, a34, *p, force, moment, aux)
        if i >= (n_cycles - 2) * n_per and i < n_cycles * n_per:
            lift.append(force[0, 0, 2])
            mom.append(moment[0, 0, 0])
            times.append(t)
    times = np.array(times)
    # Fourier coefficients over the last two whole periods
    s, c = np.sin(omega * times), np.cos(omega * times)

    def amplitude(y):
        y = np.asarray(y)
        # y = Im(X e^{iwt}) = X_r sin + X_i cos
        return 2 * np.mean(y * s) + 2j * np.mean(y * c)

    return amplitude(lift), amplitude(mom), omega


def theodorsen_loads(k, x_pa, pitch_amp, plunge_up_amp, speed, chord, rho, C):
    """Theodorsen's lift (up) and moment (nose up) about the pitch axis, complex amplitudes.

    L = pi rho b^2 (h'' + V a' - b a a'') + 2 pi rho V b C [h' + V a + b (1/2 - a) a']
    M = pi rho b^2 [b a h'' - V b (1/2 - a) a' - b^2 (1/8 + a^2) a''] + 2 pi rho V b^2 (a + 1/2) C [...]
    with h down, a = 2 x_pa - 1 (Bisplinghoff, Ashley & Halfman 1955, eq. 5-311).
    """
    b = chord / 2
    a = 2 * x_pa - 1
    w = k * speed / b
    al, h = pitch_amp, -plunge_up_amp
    hd, hdd, ald, aldd = 1j * w * h, -(w**2) * h, 1j * w * al, -(w**2) * al
    q34 = hd + speed * al + b * (0.5 - a) * ald
    lift = np.pi * rho * b**2 * (hdd + speed * ald - b * a * aldd) + 2 * np.pi * rho * speed * b * C * q34
    mom = (np.pi * rho * b**2 * (b * a * hdd - speed * b * (0.5 - a) * ald - b**2 * (0.125 + a * a) * aldd)
           + 2 * np.pi * rho * speed * b**2 * (a + 0.5) * C * q34)
    return lift, mom


@pytest.mark.parametrize("k", [0.05, 0.1, 0.3, 0.6, 1.0])
def test_unsteady_model_reproduces_theodorsen(k):
    speed, chord, rho = 50.0, 0.2, 1.2
    amp = np.radians(0.2)
    for x_pa, pitch, plunge in ((0.25, amp, 0.0), (0.4, amp, 0.0), (0.25, 0.0, 0.002)):
        lift, mom, _ = march_section(k, x_pa, pitch, plunge, speed, chord, rho)
        # (1) the marching reproduces its own rational C(k) (Jones 1940) within discretisation error
        l_j, m_j = theodorsen_loads(k, x_pa, pitch, plunge, speed, chord, rho, theodorsen_jones(k))
        assert abs(lift - l_j) < 5e-4 * abs(l_j)
        assert abs(mom - m_j) < 5e-4 * abs(l_j) * chord
        # (2) the circulatory part gives Theodorsen's exact C(k), Hankel functions (Theodorsen 1935),
        # within the 0.0143 maximum error of Jones's two-term Wagner approximation (k <= 2, computed).
        l_nc, _ = theodorsen_loads(k, x_pa, pitch, plunge, speed, chord, rho, 0.0)
        l_qs, _ = theodorsen_loads(k, x_pa, pitch, plunge, speed, chord, rho, 1.0)
        c_model = (lift - l_nc) / (l_qs - l_nc)
        assert abs(c_model - theodorsen_exact(k)) < 0.016


def test_quasi_steady_model_has_c_equal_one():
    k = 0.3
    amp = np.radians(0.2)
    lift, mom, _ = march_section(k, 0.25, amp, 0.0, unsteady=False)
    # Reference: Theodorsen's loads with C(k) = 1 (quasi-steady circulatory + non-circulatory terms).
    l_ref, m_ref = theodorsen_loads(k, 0.25, amp, 0.0, 50.0, 0.2, 1.2, 1.0)
    assert abs(lift - l_ref) < 1e-3 * abs(l_ref)
    assert abs(mom - m_ref) < 1e-3 * abs(l_ref) * 0.2


def test_compiled_polar_lookup_matches_core_polar():
    polar = load_polar("naca0012")
    p = polar_arrays(polar)
    rng = np.random.default_rng(1)
    a = rng.uniform(-4, 4, 300)
    re = 10 ** rng.uniform(4.5, 6.5, 300)
    m = rng.uniform(0, 0.8, 300)
    ref = np.array(polar.coefficients(a, re, m)).T
    got = np.array([coefficients(a[i], re[i], m[i], *p) for i in range(a.size)])
    # Reference: rotorstab.airfoil.Polar.coefficients (same interpolation), to round-off.
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)


def rectangular(airfoil, hub=0.05, length=0.95, chord=0.06, blades=2):
    return Rotor.from_dict({"blades": blades, "hub_radius": hub, "blade_length": length, "chord": chord,
                            "airfoil": airfoil})


def test_pitt_peters_lambda0_time_constant(tmp_path):
    path = tmp_path / "lin.dat"
    path.write_text(LINEAR_POLAR + "\n")
    rotor = rectangular(str(path), hub=0.02, length=0.98)
    omega = 100.0
    cond = OperatingCondition(rotor_speed=omega, collective_pitch=np.radians(8.0))
    aero = BEMAerodynamics(inflow="uniform", dynamic_inflow="pitt_peters", section_model="quasi_steady",
                           compressibility=False, stations=40)
    n = 40
    ds = aero.steady(rotor, cond, SectionMotion.zeros(2, n))
    lam_m = float(ds.inflow_ratio[0])
    dt = np.radians(2.0) / omega
    sim = aero.simulation(rotor, cond, SectionMotion.zeros(2, n), dt)
    rot = np.zeros((2, n, 3))
    rot[..., 0] = np.radians(0.05)  # a small collective step through the elastic twist
    step = SectionMotion(np.zeros((2, n, 3)), rot)
    t = np.arange(1, 1500) * dt
    lam0 = np.array([sim.advance(ti, step) is not None and sim.inflow_states[0] for ti in t])
    final = lam0[-1]
    # fit log(1 - lam/lam_inf) = -t / tau over the first two time constants
    sel = lam0 < 0.85 * final
    tau = -1.0 / np.polyfit(t[sel], np.log(1 - lam0[sel] / final), 1)[0]
    sigma = 2 * 0.06 / (np.pi * rotor.radius)
    x0 = rotor.root_cutout / rotor.radius
    # Reference: tau = (8 / 3 pi) / (Omega (4 lambda + sigma a (1 - x0^2) / 4)), Pitt-Peters apparent mass
    # closed by the blade-element thrust feedback (Carpenter & Fridovich 1953; Leishman 2006 eq. 10.127).
    tau_ref = 8 / (3 * np.pi) / (omega * (4 * lam_m + sigma * TWO_PI * (1 - x0**2) / 4))
    assert tau == pytest.approx(tau_ref, rel=0.02)


@pytest.mark.parametrize("inflow,dynamic,section", [
    ("bem", "pitt_peters", "unsteady"), ("bem", "none", "quasi_steady"),
    ("uniform", "pitt_peters", "quasi_steady"), ("uniform", "none", "unsteady")])
def test_zero_perturbation_keeps_steady_loads(inflow, dynamic, section):
    rotor = rectangular("naca0012", hub=0.091, length=0.87, chord=0.0864)
    cond = OperatingCondition(rotor_speed=1000 * np.pi / 30, collective_pitch=np.radians(8.0))
    aero = BEMAerodynamics(inflow=inflow, dynamic_inflow=dynamic, section_model=section)
    r = aero.stations(rotor)
    n = r.size
    x = (r - 0.091) / 0.87
    disp = np.zeros((2, n, 3))
    rot = np.zeros((2, n, 3))
    disp[..., 2] = 0.02 * x**2  # a trimmed-like flap-up bending
    disp[..., 1] = -0.002 * x**2  # lag back
    rot[..., 0] = np.radians(-0.8) * x  # nose-down elastic twist
    rot[..., 1] = -0.04 * x
    motion = SectionMotion(disp, rot)
    ds = aero.steady(rotor, cond, motion)
    dt = np.radians(5.0) / cond.rotor_speed
    sim = aero.simulation(rotor, cond, motion, dt)
    for i in range(1, 150):
        loads = sim.advance(i * dt, motion)
    # Conservation of a steady state: with the motion held, the time marching keeps the steady loads.
    for b in range(2):
        np.testing.assert_allclose(loads.force[b], ds.force.values, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(loads.moment[b], ds.moment.values, rtol=1e-9, atol=1e-10)


def test_collective_motion_keeps_the_blades_identical_and_the_cyclic_inflow_zero():
    rotor = rectangular("naca0012", hub=0.091, length=0.87, chord=0.0864)
    cond = OperatingCondition(rotor_speed=1000 * np.pi / 30, collective_pitch=np.radians(6.0))
    aero = BEMAerodynamics()
    r = aero.stations(rotor)
    x = (r - 0.091) / 0.87
    dt = np.radians(5.0) / cond.rotor_speed
    sim = aero.simulation(rotor, cond, SectionMotion.zeros(2, r.size), dt)
    w = 2 * np.pi * 15.0
    for i in range(1, 200):
        t = i * dt
        s, c = np.sin(w * t), np.cos(w * t)
        disp = np.zeros((2, r.size, 3))
        vel, acc, rot, angvel, angacc = (np.zeros_like(disp) for _ in range(5))
        disp[..., 2], vel[..., 2], acc[..., 2] = 0.02 * x * s, 0.02 * x * w * c, -0.02 * x * w * w * s
        disp[..., 1], vel[..., 1], acc[..., 1] = 0.005 * x * c, -0.005 * x * w * s, -0.005 * x * w * w * c
        rot[..., 0], angvel[..., 0], angacc[..., 0] = 0.01 * x * s, 0.01 * x * w * c, -0.01 * x * w * w * s
        loads = sim.advance(t, SectionMotion(disp, rot, vel, angvel, acc, angacc))
    # Symmetry of an isotropic rotor in hover: a collective motion loads every blade alike, and the
    # first-harmonic inflow (lambda_s, lambda_c) is not excited (sum over blades of sin, cos psi_b = 0).
    np.testing.assert_allclose(loads.force[1], loads.force[0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(loads.moment[1], loads.moment[0], rtol=1e-12, atol=1e-12)
    assert np.all(np.abs(sim.inflow_states[1:]) < 1e-15)
    assert abs(sim.inflow_states[0]) > 1e-6


def test_dynamic_inflow_settles_on_the_momentum_theory_of_the_steady_solution():
    # Uniform inflow: the Pitt-Peters gain 2V = 4 lambda_m is the derivative of C_T = 2 lambda^2,
    # so after a small collective step the time marching must settle on the increment of the steady
    # (uniform-momentum) solution, to second order in the step (consistency of the two paths).
    rotor = rectangular("naca0012", hub=0.091, length=0.87, chord=0.0864)
    cond = OperatingCondition(rotor_speed=1000 * np.pi / 30, collective_pitch=np.radians(8.0))
    aero = BEMAerodynamics(inflow="uniform")
    n = aero.stations(rotor).size
    step = np.radians(0.02)
    t_lo = float(aero.steady(rotor, cond.with_(collective_pitch=cond.collective_pitch - step),
                             SectionMotion.zeros(2, n)).thrust)
    t_hi = float(aero.steady(rotor, cond.with_(collective_pitch=cond.collective_pitch + step),
                             SectionMotion.zeros(2, n)).thrust)
    dt = np.radians(5.0) / cond.rotor_speed
    sim = aero.simulation(rotor, cond, SectionMotion.zeros(2, n), dt)
    t0 = 2 * float(sim.initial_loads.force[0, :, 2] @ sim.geometry.width)
    rot = np.zeros((2, n, 3))
    rot[..., 0] = step
    moved = SectionMotion(np.zeros((2, n, 3)), rot)
    for i in range(1, 600):  # 0.5 s, about 17 inflow time constants
        loads = sim.advance(i * dt, moved)
    t1 = 2 * float(loads.force[0, :, 2] @ sim.geometry.width)
    assert t1 - t0 == pytest.approx(0.5 * (t_hi - t_lo), rel=1e-4)
