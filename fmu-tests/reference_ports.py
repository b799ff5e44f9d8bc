"""Independent reference of the co-simulation ports (issue 12), built on reference_model.

Written from the ports' specification (issue 12) and docs/model.md only, never from the Rust
sources. What it adds to reference_model:

- the orifice valves: the mass flow of rear side j is G = valve_j*(p1 - p2)/RF, i.e. the side's
  chamber-exchange block of A scaled by its valve (1 = today's model, 0 = chambers separated);
  no effect with leaf springs. The valves are inputs held over each step like q1..q4;
- the ISO 2631-1 Wk weighting of the seat acceleration appended to the truck and discretized
  exactly together with it: [x'; w'] = [[A, 0], [b_w c_seat, A_w]] [x; w] + [Bq; 0] q, with
  c_seat the seat's acceleration row of A and w (8 states) at rest at the start. The weighting is
  reference_model.wk_state_space (tf2ss of the product polynomial) with a diagonal balancing
  similarity: the companion form's entries span 1 ... 7e12 and cost the combined matrix
  exponential about 5e-9 of the weighted signal's peak, the balanced form about 1e-15;
- the new outputs (seat accelerations, suspension velocities, body corner velocities, spring
  forces, wheel loads, cushion margins) as functions of the trajectory, and the calculated
  parameters static_wheel_load_* from the statics under gravity.
"""
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studies import reference_model as rm
from studies.reference_model import BODY, CARGO1, CARGO2, CORNERS, G_ACC, NZ, P_SCALE

SEAT = 4
REAR = ("rl", "rr")
VALVE_NAMES = ("valve_rl", "valve_rr")
OPEN = (1.0, 1.0)

H_VEL_NAMES = tuple(f"h_{c}_vel" for c in CORNERS)
BODY_VEL_NAMES = tuple(f"body_{c}_z_vel" for c in CORNERS)
SPRING_FORCE_NAMES = tuple(f"spring_force_{c}" for c in CORNERS)
WHEEL_LOAD_NAMES = tuple(f"wheel_load_{c}" for c in CORNERS)
MARGIN_NAMES = ("cushion1_margin", "cushion2_margin")
STATIC_LOAD_NAMES = tuple(f"static_wheel_load_{c}" for c in CORNERS)
SEAT_NAMES = ("seat_acc_z", "seat_acc_z_Wk")
# The former locals that are outputs now, with the same meaning.
PROMOTED_NAMES = rm.H_NAMES + rm.PRESSURE_NAMES
NEW_OUTPUT_NAMES = (SEAT_NAMES + H_VEL_NAMES + BODY_VEL_NAMES + SPRING_FORCE_NAMES
                    + WHEEL_LOAD_NAMES + MARGIN_NAMES)
PORT_OUTPUT_NAMES = rm.OUTPUT_NAMES + PROMOTED_NAMES + NEW_OUTPUT_NAMES
# Every signal the FMU shows along a run: the outputs and the remaining locals.
SIGNAL_NAMES = PORT_OUTPUT_NAMES + rm.DOF_NAMES + rm.VEL_NAMES


def pressure_index(side):
    """Indices (p1, p2) of rear side 0 (rl) or 1 (rr) in the truck's state."""
    return 2 * NZ + 2 * side, 2 * NZ + 2 * side + 1


def exchange_block(p, valve):
    """d(p1, p2)/dt from (p1, p2) of one air spring: G = valve*(p1 - p2)/RF leaves the main
    chamber, p1' = -(gamma R T0/V10) G, and fills the auxiliary one, p2' = +(gamma R T0/V20) G."""
    grt = p["gamma"] * p["R"] * p["T0"]
    conductance = valve / p["RF"]
    c1 = grt / p["V10"] * conductance
    c2 = grt / p["V20"] * conductance
    return np.array([[-c1, c1], [c2, -c2]])


def truck_matrix(p, valves=OPEN):
    """The truck's A (reference_model.build) with each rear side's exchange at its valve."""
    A = rm.build(p).A.copy()
    if rm.is_air(p):
        for side, valve in enumerate(valves):
            i1, i2 = pressure_index(side)
            A[i1:i2 + 1, i1:i2 + 1] = exchange_block(p, float(valve))
    return A


def weighting():
    """(A_w, b_w, c_w) of Wk: reference_model.wk_state_space, balanced by a diagonal similarity
    (w' = T^-1 w changes no transfer function), D = 0."""
    A, B, C, D = rm.wk_state_space()
    assert np.all(D == 0)
    Ab, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return Ab, B[:, 0] / scale, C[0] * scale


@dataclass
class PortsModel:
    """State X = [x (truck, 28 or 32), w (Wk, 8)]; inputs q1..q4 and the two valves."""
    p: dict
    base: rm.Model          # the truck with both valves open (reference_model.build)
    Aw: np.ndarray
    bw: np.ndarray
    cw: np.ndarray

    @property
    def nt(self):
        return self.base.n

    @property
    def n(self):
        return self.base.n + self.Aw.shape[0]

    @property
    def seat_row(self):
        """c_seat: the seat's acceleration row of A (valve independent; no Bq part)."""
        return self.base.A[NZ + SEAT]

    def A(self, valves=OPEN):
        A = np.zeros((self.n, self.n))
        A[:self.nt, :self.nt] = truck_matrix(self.p, valves)
        A[self.nt:, :self.nt] = np.outer(self.bw, self.seat_row)
        A[self.nt:, self.nt:] = self.Aw
        return A

    @property
    def Bq(self):
        """Held road inputs: Kt_i/M_i in wheel i's acceleration row."""
        B = np.zeros((self.n, 4))
        B[:self.nt] = self.base.B
        return B

    @property
    def Bqdot(self):
        """Road slopes (input derivatives): Ct_i/M_i in wheel i's acceleration row."""
        B = np.zeros((self.n, 4))
        for i, c in enumerate(CORNERS):
            B[NZ + i, i] = self.p["Ct" + c] / self.base.M[i, i]
        return B


def build(p):
    return PortsModel(p, rm.build(p), *weighting())


def initial_state(pm, q):
    """The FMU's start: the truck at equilibrium for q (chambers balanced), Wk at rest."""
    return np.concatenate([rm.equilibrium(pm.base, q), np.zeros(pm.n - pm.nt)])


def discretize(pm, h, valves=OPEN):
    """Exact step of length h: X+ = Phi X + Gam0 q0 + Gam1 r for q(t + s) = q0 + s r."""
    n = pm.n
    aug = np.zeros((n + 8, n + 8))
    aug[:n, :n] = pm.A(valves)
    aug[:n, n:n + 4] = pm.Bq
    aug[:n, n + 4:] = pm.Bqdot
    aug[n:n + 4, n + 4:] = np.eye(4)
    E = scipy.linalg.expm(aug * h)
    return E[:n, :n], E[:n, n:n + 4], E[:n, n + 4:]


def _steps(u, h, valves, slopes):
    u = np.asarray(u, float)
    hs = np.broadcast_to(np.asarray(h, float), (len(u),))
    vs = np.broadcast_to(np.asarray(valves, float), (len(u), 2))
    rs = np.zeros_like(u) if slopes is None else np.asarray(slopes, float)
    return u, hs, vs, rs


def simulate(pm, X0, u, h, valves=OPEN, slopes=None):
    """States at t_0..t_N; over step k the road is u[k] (+ s*slopes[k]) and the valves
    valves[k] (a pair, or one pair per step); h a step size or one per step."""
    u, hs, vs, rs = _steps(u, h, valves, slopes)
    cache = {}
    xs = [np.asarray(X0, float)]
    for uk, hk, vk, rk in zip(u, hs, vs, rs):
        key = (hk, vk[0], vk[1])
        if key not in cache:
            cache[key] = discretize(pm, hk, vk)
        Phi, G0, G1 = cache[key]
        xs.append(Phi @ xs[-1] + G0 @ uk + G1 @ rk)
    return np.array(xs)


def weighting_foh(pm, dt):
    """The weighting alone over dt with its input (the seat acceleration) linear over the step:
    w+ = Phi w + Gam0 a0 + Gam1 (a1 - a0)/dt."""
    m = len(pm.bw)
    aug = np.zeros((m + 2, m + 2))
    aug[:m, :m], aug[:m, m], aug[m, m + 1] = pm.Aw, pm.bw, 1.0
    E = scipy.linalg.expm(aug * dt)
    return E[:m, :m], E[:m, m], E[:m, m + 1]


def simulate_rk4(pm, X0, u, h, valves=OPEN, substeps=1):
    """Classical RK4 of the truck, inputs and valves held over each step; the weighting, which
    feeds nothing back, stepped exactly over each sub-step on the seat acceleration taken
    linear between the sub-step's ends (as docs/model.md says the FMU's rk4 does)."""
    u, hs, vs, _ = _steps(u, h, valves, None)
    cache, weighting = {}, {}
    xs = [np.asarray(X0, float)]
    nt = pm.nt
    for uk, hk, vk in zip(u, hs, vs):
        key = (vk[0], vk[1])
        if key not in cache:
            cache[key] = pm.A(vk)
        A, b = cache[key], pm.Bq @ uk
        f = lambda z: A @ z + b
        x, dt = xs[-1], hk / substeps
        if dt not in weighting:
            weighting[dt] = weighting_foh(pm, dt)
        Phi, g0, g1 = weighting[dt]
        for _ in range(substeps):
            a0 = pm.seat_row @ x[:nt]
            k1 = f(x)
            k2 = f(x + dt / 2 * k1)
            k3 = f(x + dt / 2 * k2)
            k4 = f(x + dt * k3)
            nxt = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            a1 = pm.seat_row @ nxt[:nt]
            nxt[nt:] = Phi @ x[nt:] + g0 * a0 + g1 * (a1 - a0) / dt
            x = nxt
        xs.append(x)
    return np.array(xs)


def held_inputs(u):
    """(N+1, ...) the inputs in effect at t_0..t_N of a run that sets u[k] at t_k and reads after
    each step: u[0] at t_0 (set before exitInitializationMode), u[k-1] at t_k."""
    u = np.asarray(u, float)
    return np.concatenate([u[:1], u])


# --- outputs as functions of the trajectory -----------------------------------------------------

def corner_rows(p):
    """b(x_i, y_i): the body corner above suspension i, one 14-vector per corner."""
    return {c: rm.point(BODY, *rm.corner_xy(p)[c]) for c in CORNERS}


def static_compressions(p):
    """Static compression of the lower and the upper cushion: (Mc1 + Mc2) g/(Kc 4ab), Mc2 g/(Kc 4ab)."""
    area = p["cargo_length"] * p["cargo_width"]          # 4ab
    lower, upper = rm.layer_masses(p)
    return (lower + upper) * G_ACC / (p["Kc"] * area), upper * G_ACC / (p["Kc"] * area)


def cushion_corner_rows(p):
    """(lower, upper): 4 x 14 arrays, the dynamic compression at the footprint corners (xi, eta)."""
    a, b = p["cargo_length"] / 2, p["cargo_width"] / 2
    corners = [(xi, eta) for xi in (a, -a) for eta in (b, -b)]
    lower = [rm.point(BODY, -p["L9"] + xi, eta) - rm.point(CARGO1, xi, eta) for xi, eta in corners]
    upper = [rm.point(CARGO1, xi, eta) - rm.point(CARGO2, xi, eta) for xi, eta in corners]
    return np.array(lower), np.array(upper)


def cushion_margins(p, Z):
    """Static compression plus the smallest dynamic compression over the footprint corners."""
    Z = np.atleast_2d(Z)
    lower, upper = cushion_corner_rows(p)
    s1, s2 = static_compressions(p)
    return {"cushion1_margin": s1 + (Z @ lower.T).min(axis=1),
            "cushion2_margin": s2 + (Z @ upper.T).min(axis=1)}


def spring_forces(p, Z, pressures=None):
    """Force of suspension i, positive in compression: K_i h_i (front; rear leaf), and for a rear
    air side 2 (A0 p1 + KA h) with p1 the main-chamber deviation in Pa. `pressures`: (N, 4)
    deviations p1_rl, p2_rl, p1_rr, p2_rr in Pa (air only)."""
    Z = np.atleast_2d(Z)
    rows = rm.suspension_rows(p)
    out = {}
    for c in CORNERS:
        h = Z @ rows[c]
        if c in REAR and rm.is_air(p):
            p1 = np.atleast_2d(pressures)[:, 2 * REAR.index(c)]
            out["spring_force_" + c] = 2 * (p["A0"] * p1 + rm.air_constants(p)["KA"] * h)
        else:
            out["spring_force_" + c] = p["K" + c] * h
    return out


def wheel_loads(p, Z, Zdot, q, qdot=None):
    """Kt_i (q_i - Z_i) + Ct_i (qdot_i - Zdot_i): the dynamic tyre force, positive as a load."""
    Z, Zdot, q = np.atleast_2d(Z), np.atleast_2d(Zdot), np.atleast_2d(q)
    qdot = np.zeros_like(q) if qdot is None else np.atleast_2d(qdot)
    return {"wheel_load_" + c: p["Kt" + c] * (q[:, i] - Z[:, i]) + p["Ct" + c] * (qdot[:, i] - Zdot[:, i])
            for i, c in enumerate(CORNERS)}


def signals(pm, X, q, qdot=None):
    """Name -> array over the samples of X for every name of SIGNAL_NAMES.

    q (and qdot, default 0): the road inputs in effect at each sample (held_inputs for a run);
    only the wheel loads depend on them.
    """
    X = np.atleast_2d(X)
    p = pm.p
    x, w = X[:, :pm.nt], X[:, pm.nt:]
    Z, Zdot = x[:, :NZ], x[:, NZ:2 * NZ]
    out = dict(zip(rm.OUTPUT_NAMES, pm.base.outputs(x).T))
    out.update(pm.base.locals(x))
    out["seat_acc_z"] = x @ pm.seat_row
    out["seat_acc_z_Wk"] = w @ pm.cw
    rows, body = rm.suspension_rows(p), corner_rows(p)
    for c in CORNERS:
        out[f"h_{c}_vel"] = Zdot @ rows[c]
        out[f"body_{c}_z_vel"] = Zdot @ body[c]
    dev = x[:, 2 * NZ:] * P_SCALE if rm.is_air(p) else None
    out.update(spring_forces(p, Z, dev))
    out.update(wheel_loads(p, Z, Zdot, q, qdot))
    out.update(cushion_margins(p, Z))
    return out


def run_signals(p, u, h, valves=OPEN, X0=None):
    """The reference for an FMU run (u[k] and valves[k] held over step k, read after each step):
    (signals at t_0..t_N, states)."""
    pm = build(p)
    X0 = initial_state(pm, u[0]) if X0 is None else X0
    X = simulate(pm, X0, u, h, valves)
    return signals(pm, X, held_inputs(u)), X


# --- statics under gravity ----------------------------------------------------------------------

def static_stiffness(p):
    """K_static: K plus the suspension springs at their static stiffness (air: 2 (KV12 + KA) a
    side, the chambers balanced)."""
    K, _ = rm.stiffness_damping(p)      # tyres, seat, cushions, front springs, rear leaf or 2 KA
    if rm.is_air(p):
        rows = rm.suspension_rows(p)
        for c in REAR:
            K = K + 2 * rm.air_constants(p)["KV12"] * np.outer(rows[c], rows[c])
    return K


def gravity_load(p):
    """-g times the mass carried by each coordinate: wheels, seat, body, both layers (their shares of Mc);
    no moments, since each mass sits at the origin of its own coordinates."""
    m = np.zeros(NZ)
    m[:4] = [p["M" + c] for c in CORNERS]
    m[SEAT], m[BODY] = p["Ms"], p["Mb"]
    m[CARGO1], m[CARGO2] = rm.layer_masses(p)
    return -G_ACC * m


def static_deflection(p):
    """Z of the static sag under gravity: K_static Z = -g m."""
    return np.linalg.solve(static_stiffness(p), gravity_load(p))


def static_wheel_loads(p):
    """static_wheel_load_i = -Kt_i Z_i of the sag [N], positive as a load."""
    Z = static_deflection(p)
    return {f"static_wheel_load_{c}": -p["Kt" + c] * Z[i] for i, c in enumerate(CORNERS)}


def total_mass(p):
    return sum(p["M" + c] for c in CORNERS) + p["Ms"] + p["Mb"] + p["Mc"]


def axle_loads(p):
    """(front, rear) static axle loads by the lever rule about the body CM [N]."""
    L1, L2 = p["L1"], p["L2"]
    rear_sprung = G_ACC * (p["Mb"] * L1 + p["Ms"] * (L1 - p["L6"]) + p["Mc"] * (L1 + p["L9"])) / (L1 + L2)
    rear = rear_sprung + G_ACC * (p["Mrl"] + p["Mrr"])
    return G_ACC * total_mass(p) - rear, rear


# --- what one air spring shows ------------------------------------------------------------------

def side_stiffness(pm, side, valves, omega):
    """Kair(j omega) = F/h of one spring of rear side `side`, read off the assembled A: the
    pressure-rise coefficient in its p1 row and its 2 x 2 exchange block."""
    A = pm.A(valves)
    i1, i2 = pressure_index(side)
    c_h = A[i1, NZ + 2 + side] * P_SCALE     # the p1 row is c_h g^T Zdot; g has 1 at the wheel
    Ap = A[i1:i2 + 1, i1:i2 + 1]
    ka = rm.air_constants(pm.p)["KA"]
    out = []
    for w in np.atleast_1d(omega):
        pr = np.linalg.solve(1j * w * np.eye(2) - Ap, np.array([c_h * 1j * w, 0.0]))   # Pa per m
        out.append(pm.p["A0"] * pr[0] + ka)
    return np.array(out)


def weighted_seat_response(pm, omega, valves=OPEN):
    """(len(omega), 4): from q to seat_acc_z_Wk of the combined continuous system."""
    A, B = pm.A(valves), pm.Bq
    out = []
    for w in np.atleast_1d(omega):
        X = np.linalg.solve(1j * w * np.eye(pm.n) - A, B)
        out.append(pm.cw @ X[pm.nt:])
    return np.array(out)


def seat_response(pm, omega, valves=OPEN):
    """(len(omega), 4): from q to seat_acc_z of the truck alone."""
    A, B = truck_matrix(pm.p, valves), pm.base.B
    out = []
    for w in np.atleast_1d(omega):
        X = np.linalg.solve(1j * w * np.eye(pm.nt) - A, B)
        out.append(pm.seat_row @ X)
    return np.array(out)


def valve_schedule(n, segments):
    """(n, 2) valve positions, one pair per step, from [(steps, (v_rl, v_rr)) or (steps, "square")]
    in order; "square" alternates (0, 1) and (1, 0) from step to step; open after the last."""
    out = np.ones((n, 2))
    k = 0
    for steps, value in segments:
        steps = min(steps, n - k)
        if isinstance(value, str):
            assert value == "square", value
            phase = np.arange(steps) % 2
            out[k:k + steps] = np.column_stack([phase, 1 - phase])
        else:
            out[k:k + steps] = value
        k += steps
    return out
