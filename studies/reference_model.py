"""Independent numpy reference of the VehicleCargo model (docs/model.md).

Written from the model's specification (docs/model.md) and the paper's Tables 1-3 only, never
from the Rust sources, so that an agreement with the FMU is evidence and not a copy. The matrices
are assembled from the kinematics of points (a point (x, y) of a rigid layer moves
z = Z - x*theta + y*phi) and from the potential energy of each spring; the cargo cushions are
integrated over their footprint by Gauss quadrature instead of the lumped formulas (a self-test
compares the two).

Pressure states are kept in MPa (deviations from P10): pressures are ~1e5 Pa while displacements
are ~1e-3 m, and expm is better conditioned with comparable magnitudes.
"""
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

G_ACC = 9.81            # docs/model.md: the static-load formula uses g = 9.81 m/s2
P_SCALE = 1e6           # pressure states in MPa

# Defaults: docs/interface.md / the paper's Tables 1-3, under the FMU's variable names.
DEFAULTS = dict(
    RF=0.5e6, P10=0.57e6, Kc=3.9e5, Cc=3460.0, Mc=3000.0, cargo_split=0.5,
    cargo_length=4.0, cargo_width=1.6, cargo_height=1.0, L9=2.1,
    Mb=3400.0, Ms=150.0, Mfl=325.0, Mfr=325.0, Mrl=525.0, Mrr=525.0,
    Ib_pitch=11970.0, Ib_roll=1023.0, Ks=8e3, Cs=1e3,
    Kfl=1.7e5, Kfr=1.7e5, Krl=4.8e5, Krr=4.8e5,
    Cfl=7e3, Cfr=7e3, Crl=1.4e4, Crr=1.4e4,
    Ktfl=9.6e5, Ktfr=9.6e5, Ktrl=1.92e6, Ktrr=1.92e6,
    Ctfl=0.0, Ctfr=0.0, Ctrl=0.0, Ctrr=0.0,
    L1=2.2, L2=4.3, L3=0.97, L4=0.93, L5=0.1, L6=0.3,
    A0=0.01667, gamma=1.4, nu=0.01686, alpha=-0.1138, V10=0.00292, V20=0.012,
    R=286.9, T0=293.0, PA=0.10e6,
    rearSuspension="air", integrator="exact", rk4_step=0.0025, levelling="off", rtol=1e-6, modelType="linear",
)

CORNERS = ("fl", "fr", "rl", "rr")
# The 14 coordinates in the paper's order, under the FMU's local-variable names.
DOF_NAMES = ("wheel_fl_z", "wheel_fr_z", "wheel_rl_z", "wheel_rr_z", "seat_z",
             "body_z", "body_pitch", "body_roll",
             "cargo1_z", "cargo1_pitch", "cargo1_roll",
             "cargo2_z", "cargo2_pitch", "cargo2_roll")
VEL_NAMES = tuple(n + "_vel" for n in DOF_NAMES)
PRESSURE_NAMES = ("p1_rl", "p2_rl", "p1_rr", "p2_rr")
H_NAMES = tuple("h_" + c for c in CORNERS)
OUTPUT_NAMES = ("floor_acc_z", "floor_acc_pitch", "floor_acc_roll",
                "cargo1_acc_z", "cargo1_acc_pitch", "cargo1_acc_roll",
                "cargo2_acc_z", "cargo2_acc_pitch", "cargo2_acc_roll",
                "floor_cargo_acc_z")
NZ = 14
BODY, CARGO1, CARGO2 = 5, 8, 11     # index of the vertical coordinate of each rigid layer


def params(**overrides):
    """The default parameter set with some values replaced (unknown names are an error)."""
    unknown = set(overrides) - set(DEFAULTS)
    if unknown:
        raise KeyError(f"unknown parameters {sorted(unknown)}")
    return {**DEFAULTS, **overrides}


def unit(k):
    e = np.zeros(NZ)
    e[k] = 1.0
    return e


def point(layer, x, y):
    """Row vector: vertical motion of the point (x, y) of a rigid layer (pitch nose-down, roll left up)."""
    return unit(layer) - x * unit(layer + 1) + y * unit(layer + 2)


def corner_xy(p):
    return {"fl": (p["L1"], p["L3"]), "fr": (p["L1"], -p["L3"]),
            "rl": (-p["L2"], p["L4"]), "rr": (-p["L2"], -p["L4"])}


def suspension_rows(p):
    """h_i = wheel minus body corner (compression positive), one 14-vector per corner."""
    return {c: unit(i) - point(BODY, *corner_xy(p)[c]) for i, c in enumerate(CORNERS)}


def cushion_matrix(p, lower, lower_x, upper):
    """Integral over the footprint of d d^T, d = relative vertical motion of the two faces.

    The footprint is centred under the cargo CM; `lower_x` is that centre in the lower layer's
    frame. A 2x2 Gauss-Legendre rule is exact for the quadratic integrand.
    """
    a, b = p["cargo_length"] / 2, p["cargo_width"] / 2
    nodes = np.array([-1.0, 1.0]) / math.sqrt(3.0)
    out = np.zeros((NZ, NZ))
    for u in nodes:
        for v in nodes:
            x, y = a * u, b * v
            d = point(upper, x, y) - point(lower, lower_x + x, y)
            out += np.outer(d, d) * (a * b)          # Gauss weights 1 x 1, Jacobian a*b
    return out


def layer_masses(p):
    """(lower, upper): the lower layer carries cargo_split of Mc, the upper the rest."""
    return p["cargo_split"] * p["Mc"], (1 - p["cargo_split"]) * p["Mc"]


def cargo_inertia(p, layer=0):
    """(pitch, roll) inertia of a layer (0 lower, 1 upper): both are the same uniform box."""
    m = layer_masses(p)[layer]
    L, W, H = p["cargo_length"], p["cargo_width"], p["cargo_height"]
    return m * (L**2 + H**2) / 12, m * (W**2 + H**2) / 12


def mass_matrix(p):
    (m1, m2), (ip1, ir1), (ip2, ir2) = layer_masses(p), cargo_inertia(p, 0), cargo_inertia(p, 1)
    return np.diag([p["Mfl"], p["Mfr"], p["Mrl"], p["Mrr"], p["Ms"],
                    p["Mb"], p["Ib_pitch"], p["Ib_roll"],
                    m1, ip1, ir1, m2, ip2, ir2])


def air_constants(p):
    """Per-spring constants of the linearized air spring (docs/model.md)."""
    g, P10 = p["gamma"], p10_used(p)
    kv1 = g * P10 * p["nu"] * p["A0"] / p["V10"]
    kv12 = g * P10 * p["nu"] * p["A0"] / (p["V10"] + p["V20"])
    ka = -(P10 - p["PA"]) * p["alpha"]
    tau = p["RF"] * p["V10"] * p["V20"] / (g * p["R"] * p["T0"] * (p["V10"] + p["V20"]))
    return dict(KV1=kv1, KV12=kv12, KA=ka, tau=tau)


def is_air(p):
    return p["rearSuspension"] == "air"


def stiffness_damping(p):
    """K and C from the element list: every element adds k g g^T (and c g g^T)."""
    K = np.zeros((NZ, NZ))
    C = np.zeros((NZ, NZ))
    rows = suspension_rows(p)
    for i, c in enumerate(CORNERS):
        K += p["Kt" + c] * np.outer(unit(i), unit(i))
        C += p["Ct" + c] * np.outer(unit(i), unit(i))
        C += p["C" + c] * np.outer(rows[c], rows[c])
        if c in ("fl", "fr") or not is_air(p):
            K += p["K" + c] * np.outer(rows[c], rows[c])
        else:   # two air springs per side; their area term K_A*h is a plain spring
            K += 2 * air_constants(p)["KA"] * np.outer(rows[c], rows[c])
    seat = unit(4) - point(BODY, p["L6"], p["L5"])
    K += p["Ks"] * np.outer(seat, seat)
    C += p["Cs"] * np.outer(seat, seat)
    cushions = cushion_matrix(p, BODY, -p["L9"], CARGO1) + cushion_matrix(p, CARGO1, 0.0, CARGO2)
    K += p["Kc"] * cushions
    C += p["Cc"] * cushions
    return K, C


@dataclass
class Model:
    """x' = A x + B u (u = q1..q4), y = Cy x; state x = [Z, Zdot, p1_rl, p2_rl, p1_rr, p2_rr (MPa)]."""
    p: dict
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    A: np.ndarray
    B: np.ndarray
    Cy: np.ndarray

    @property
    def n(self):
        return self.A.shape[0]

    def outputs(self, x):
        """Rows of Zddot (no direct feedthrough: the road acts on the wheels only)."""
        return x @ self.Cy.T

    def locals(self, x):
        """Name -> value (or array over time) of the FMU's observable locals."""
        x = np.atleast_2d(x)
        out = {n: x[:, k] for k, n in enumerate(DOF_NAMES)}
        out.update({n: x[:, NZ + k] for k, n in enumerate(VEL_NAMES)})
        rows = suspension_rows(self.p)
        out.update({"h_" + c: x[:, :NZ] @ rows[c] for c in CORNERS})
        for k, n in enumerate(PRESSURE_NAMES):
            dev = x[:, 2 * NZ + k] * P_SCALE if is_air(self.p) else 0.0 * x[:, 0]
            out[n] = p10_used(self.p) + dev
        return out


def build(p):
    """State-space model for parameter set p."""
    M, (K, C) = mass_matrix(p), stiffness_damping(p)
    Minv = np.diag(1.0 / np.diag(M))
    rows = suspension_rows(p)
    npr = 4 if is_air(p) else 0
    n = 2 * NZ + npr
    A = np.zeros((n, n))
    A[:NZ, NZ:2 * NZ] = np.eye(NZ)
    A[NZ:2 * NZ, :NZ] = -Minv @ K
    A[NZ:2 * NZ, NZ:2 * NZ] = -Minv @ C
    if is_air(p):
        g, RT = p["gamma"], p["R"] * p["T0"]
        for s, c in enumerate(("rl", "rr")):
            i1, i2 = 2 * NZ + 2 * s, 2 * NZ + 2 * s + 1
            # side force 2*A0*p1 (plus the K_A part already in K), -g*F on the coordinates
            A[NZ:2 * NZ, i1] = -Minv @ rows[c] * 2 * p["A0"] * P_SCALE
            A[i1, NZ:2 * NZ] = g * p10_used(p) * p["nu"] / p["V10"] * rows[c] / P_SCALE
            flow1 = g * RT / (p["V10"] * p["RF"])          # G = (p1 - p2)/RF
            flow2 = g * RT / (p["V20"] * p["RF"])
            A[i1, i1], A[i1, i2] = -flow1, flow1
            A[i2, i1], A[i2, i2] = flow2, -flow2
    B = np.zeros((n, 4))     # held inputs: the tyre-damping term Ct*qdot vanishes inside a step
    for i, c in enumerate(CORNERS):
        B[NZ + i, i] = p["Kt" + c] / M[i, i]
    acc = A[NZ:2 * NZ]
    Cy = np.vstack([acc[BODY], acc[BODY + 1], acc[BODY + 2],
                    acc[CARGO1], acc[CARGO1 + 1], acc[CARGO1 + 2],
                    acc[CARGO2], acc[CARGO2 + 1], acc[CARGO2 + 2],
                    acc[BODY] + p["L9"] * acc[BODY + 1]])
    return Model(p, M, K, C, A, B, Cy)


def equilibrium(m, q):
    """Static equilibrium for constant q, chambers balanced (p1 = p2).

    The gas invariant V10*p1 + V20*p2 = gamma*P10*nu*h makes A singular in air mode, so solve
    the static force balance with the balanced-chamber stiffness instead of A x = -B u.
    """
    p = m.p
    Keq = m.K.copy()
    rows = suspension_rows(p)
    kv12 = air_constants(p)["KV12"]
    if is_air(p):
        for c in ("rl", "rr"):
            Keq += 2 * kv12 * np.outer(rows[c], rows[c])
    Q = np.array([p["Kt" + c] for c in CORNERS]) * np.asarray(q, float)
    Z = np.linalg.solve(Keq, np.concatenate([Q, np.zeros(NZ - 4)]))
    x = np.concatenate([Z, np.zeros(NZ)])
    if is_air(p):
        pr = [kv12 / p["A0"] * (rows[c] @ Z) / P_SCALE for c in ("rl", "rr")]
        x = np.concatenate([x, [pr[0], pr[0], pr[1], pr[1]]])
    return x


def zoh(m, h):
    """Exact discretization with the input held: x+ = Phi x + Gam u."""
    n, nu = m.B.shape
    aug = np.zeros((n + nu, n + nu))
    aug[:n, :n], aug[:n, n:] = m.A, m.B
    E = scipy.linalg.expm(aug * h)
    return E[:n, :n], E[:n, n:]


def simulate_zoh(m, x0, u, h):
    """States at t_0..t_N for inputs u[k] held over step k of length h (scalar or N sizes)."""
    hs = np.broadcast_to(np.asarray(h, float), (len(u),))
    cache = {}
    xs = [x0]
    for uk, hk in zip(u, hs):
        if hk not in cache:
            cache[hk] = zoh(m, hk)
        Phi, Gam = cache[hk]
        xs.append(Phi @ xs[-1] + Gam @ uk)
    return np.array(xs)


def rk4_step(m, x, u, h):
    f = lambda z: m.A @ z + m.B @ u
    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def simulate_rk4(m, x0, u, h, substeps=1):
    """Plain classical RK4, `substeps` equal sub-steps per communication step, input held."""
    xs = [x0]
    for uk in u:
        x = xs[-1]
        for _ in range(substeps):
            x = rk4_step(m, x, uk, h / substeps)
        xs.append(x)
    return np.array(xs)


def freq_response(m, omega):
    """H(j omega): outputs per input, shape (len(omega), 10, 4)."""
    omega = np.atleast_1d(omega)
    eye = np.eye(m.n)
    X = np.linalg.solve(1j * omega[:, None, None] * eye - m.A, np.broadcast_to(m.B, (len(omega),) + m.B.shape))
    return m.Cy @ X


def sampled_zoh_response(m, omega, T, terms=200):
    """Steady-state gain from a sampled sine, held over steps of T, to the sampled outputs.

    Uses only the continuous model: holding a sampled sine creates the spectral lines
    w_k = omega + k*2pi/T, and sampling folds them back, so
    H_T = (1 - e^{-j omega T})/T * sum_k H(j w_k)/(j w_k).
    The terms fall off like 1/w_k^2; the two leading terms of H(s) = Cy B/s + Cy A B/s^2 + ...
    are summed in closed form (sum 1/(x + k pi)^2 = 1/sin^2 x, sum 1/(x + k pi)^3 = cos x/sin^3 x)
    and only the remainder, ~1/w_k^4, is summed numerically.
    """
    ks = np.arange(-terms, terms + 1)
    w = omega + ks * 2 * math.pi / T
    c1, c2 = m.Cy @ m.B, m.Cy @ m.A @ m.B
    s = 1j * w[:, None, None]
    total = np.sum(freq_response(m, w) / s - c1 / s**2 - c2 / s**3, axis=0)
    x = omega * T / 2
    total += c1 * -(T / 2) ** 2 / math.sin(x) ** 2            # sum 1/(j w_k)^2
    total += c2 * 1j * (T / 2) ** 3 * math.cos(x) / math.sin(x) ** 3   # sum 1/(j w_k)^3
    return (1 - np.exp(-1j * omega * T)) / T * total


def air_spring_stiffness(p, omega):
    """Kair(j omega) = F/h of one spring, from its own 2-state pressure model."""
    g, RT = p["gamma"], p["R"] * p["T0"]
    Ap = np.array([[-g * RT / (p["V10"] * p["RF"]), g * RT / (p["V10"] * p["RF"])],
                   [g * RT / (p["V20"] * p["RF"]), -g * RT / (p["V20"] * p["RF"])]])
    bp = np.array([g * p10_used(p) * p["nu"] / p["V10"], 0.0])      # driven by hdot
    ka = air_constants(p)["KA"]
    out = []
    for w in np.atleast_1d(omega):
        pr = np.linalg.solve(1j * w * np.eye(2) - Ap, bp * 1j * w)   # per unit h
        out.append(p["A0"] * pr[0] + ka)
    return np.array(out)


def air_spring_stiffness_closed_form(p, omega):
    """The paper's Eq. 7 (docs/model.md): Kair(s) = [s tau (KV1 + KA) + KV12 + KA] / (s tau + 1)."""
    k = air_constants(p)
    s = 1j * np.atleast_1d(omega)
    return (s * k["tau"] * (k["KV1"] + k["KA"]) + k["KV12"] + k["KA"]) / (s * k["tau"] + 1)


def p10_static(p):
    """Main-chamber pressure that carries the rear static load (two springs per side)."""
    L1 = p["L1"]
    rear = G_ACC * (p["Mb"] * L1 + p["Ms"] * (L1 - p["L6"]) + p["Mc"] * (L1 + p["L9"])) / (L1 + p["L2"])
    return p["PA"] + rear / 2 / (2 * p["A0"])


def p10_used(p):
    """The pressure the air springs run at: P10, or P10_static behind a levelling valve."""
    return p10_static(p) if p["levelling"] == "on" and is_air(p) else p["P10"]


# --- ISO 2631-1:1997 Annex A frequency weighting of the seat acceleration -------------------
# Written from the standard's section formulas (docs/model.md), as numpy polynomials in s
# (highest power first): Wk = Hh*Hl*Ht*Hs (vertical), Wd = Hh*Hl*Ht with f3 = f4 = 2 Hz and no
# Hs (horizontal). Hs carries no gain factor: it rises from (f5/f6)^2 = 0.5 to 1, which is what
# reproduces the standard's Table 3.

def _weighting_sections(vertical=True):
    """(numerator, denominator) polynomial pairs of the sections, in s."""
    tau = 2 * math.pi
    w1, q1 = tau * 0.4, 1 / math.sqrt(2)
    w2, q2 = tau * 100.0, 1 / math.sqrt(2)
    w3 = w4 = tau * (12.5 if vertical else 2.0)
    q4 = 0.63
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / q1, w1**2]),                        # Hh = s^2/(s^2 + w1 s/Q1 + w1^2)
        ([w2**2], [1.0, w2 / q2, w2**2]),                                # Hl = w2^2/(s^2 + w2 s/Q2 + w2^2)
        ([1 / w3, 1.0], [1 / w4**2, 1 / (w4 * q4), 1.0]),                # Ht = (1 + s/w3)/(1 + s/(w4 Q4) + s^2/w4^2)
    ]
    if vertical:
        w5, q5, w6, q6 = tau * 2.37, 0.91, tau * 3.35, 0.91
        sections.append(([1.0, w5 / q5, w5**2], [1.0, w6 / q6, w6**2]))  # Hs
    return sections


def weighting_tf(vertical=True):
    """The weighting as one rational function (num, den), polynomials in s."""
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in _weighting_sections(vertical):
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def wk_response(f, vertical=True):
    """Wk(j 2 pi f) (Wd with vertical=False), the product of the section polynomials."""
    s = 2j * math.pi * np.asarray(f, dtype=float)
    out = np.ones_like(s)
    for n, d in _weighting_sections(vertical):
        out = out * np.polyval(n, s) / np.polyval(d, s)
    return out


def wd_response(f):
    return wk_response(f, vertical=False)


def wk_state_space(vertical=True):
    """(A, B, C, D) of Wk (Wd with vertical=False) by scipy.signal.tf2ss of the product: a
    controllable canonical form, a different realization from the Rust cascade on purpose."""
    num, den = weighting_tf(vertical)
    return scipy.signal.tf2ss(num, den)


def state_space_response(A, B, C, D, f):
    """C (j w I - A)^-1 B + D at the frequencies f [Hz]."""
    out = []
    for fk in np.atleast_1d(f):
        x = np.linalg.solve(2j * math.pi * fk * np.eye(A.shape[0]) - A, B)
        out.append((C @ x + D).item())
    return np.array(out)
