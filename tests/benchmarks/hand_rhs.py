"""The nonlinear right-hand side written by hand from docs/model.md, for speed.

This is an independent writing of the model (nothing here is derived from
model/ or codegen/): suspension deflections and forces spelled out, Eq. 14
per wheelset with the Vermeulen-Johnson saturation factor, the exact flange
dead band, a diagonal mass matrix. It serves two purposes:

- the yardstick of the rhs-cost benchmark (the generated rhs should cost at
  most 1.5 times this), and
- a check of the generated rhs: both must agree to rtol 1e-10
  (``max_relative_difference``); a benchmark ratio of two different models
  would mean nothing.

Parameter vector: ``P = parameter_vector(ps.values)``, in the order ``NAMES``.
Only the exact dead band is written (``flange_smoothing`` must be 0).
"""

import math

import numba
import numpy as np

G = 9.81  # [m/s^2], docs/model.md

# Order of the hand parameter vector P (deliberately not the generated order).
NAMES = (
    "m_c", "I_cz", "I_cx", "m_b", "I_bz", "I_bx", "m_o", "I_oz", "I_oy",
    "k_cy", "rho_cy", "k_cx", "rho_cx", "k_cz", "rho_cz",
    "k_oy", "rho_oy", "k_ox", "rho_ox", "k_oz", "rho_oz",
    "l", "a", "d_s", "d_o", "h_cc", "h_cb", "h_ob",
    "e", "r0", "lam", "Q", "f11", "f12", "f22", "f33", "mu",
    "delta_fl", "k_fl", "gyro_lateral", "wheelset_roll_primary",
)
(M_C, I_CZ, I_CX, M_B, I_BZ, I_BX, M_O, I_OZ, I_OY,
 K_CY, RHO_CY, K_CX, RHO_CX, K_CZ, RHO_CZ,
 K_OY, RHO_OY, K_OX, RHO_OX, K_OZ, RHO_OZ,
 L, A, D_S, D_O, H_CC, H_CB, H_OB,
 E, R0, LAM, QW, F11, F12, F22, F33, MU,
 DELTA_FL, K_FL, GYRO_LATERAL, WHEELSET_ROLL_PRIMARY) = range(len(NAMES))

N = 17  # coordinates; state x = [q, q'] has 2N entries


def parameter_vector(values):
    """P for ``hand_rhs`` from a dict name -> float (``ParameterSet.values``).

    Raises
    ------
    ValueError
        If ``flange_smoothing`` is not 0: only the exact dead band is written here.
    """
    if values.get("flange_smoothing", 0.0) != 0.0:
        raise ValueError("hand_rhs implements the exact flange dead band only (flange_smoothing = 0)")
    return np.array([float(values[name]) for name in NAMES])


@numba.njit(cache=True, error_model="numpy")
def hand_rhs(t, x, v, P, u, out):
    """Fill out (34,) with x' = [q', M^-1 F(x, u)] of the nonlinear model.

    Same signature as ``railsim.generated.paper.rhs`` except that P is in the order
    ``NAMES``. u = [eta_1..eta_4, F_d1, F_d2, then kappa and cant under the carbody, bogie 1,
    bogie 2, wheelsets 1..4] (docs/model.md, "Curves"). t is unused (autonomous model).
    """
    l = P[L]
    a = P[A]
    h_cc = P[H_CC]
    h_cb = P[H_CB]
    h_ob = P[H_OB]
    two_ds2 = 2.0 * P[D_S] * P[D_S]
    two_do2 = 2.0 * P[D_O] * P[D_O]
    k_cy2 = 2.0 * P[K_CY]
    c_cy2 = 2.0 * P[RHO_CY]
    k_oy2 = 2.0 * P[K_OY]
    c_oy2 = 2.0 * P[RHO_OY]
    k_cx = P[K_CX]
    c_cx = P[RHO_CX]
    k_cz = P[K_CZ]
    c_cz = P[RHO_CZ]
    k_ox = P[K_OX]
    c_ox = P[RHO_OX]
    k_oz = P[K_OZ]
    c_oz = P[RHO_OZ]
    e = P[E]
    r0 = P[R0]
    lam = P[LAM]
    Qw = P[QW]
    f11 = P[F11]
    f12 = P[F12]
    f22 = P[F22]
    f33 = P[F33]
    muQ = P[MU] * Qw
    inv_muQ = 1.0 / muQ
    delta = P[DELTA_FL]
    k_fl = P[K_FL]
    lam_e = lam / e
    lam_r0 = lam / r0
    kappa = 1.0 + r0 * lam_e
    inv_v = 1.0 / v
    gyro = P[I_OY] * v * lam_e / r0           # I_oy (v/r0)(lam/e)
    gyro_y = P[GYRO_LATERAL] * gyro
    roll_y = P[WHEELSET_ROLL_PRIMARY] * lam_e  # d(phi_i)/d(y_i) seen by the primary vertical springs

    # q' part of x'; the force part is accumulated in out[N:] and scaled by 1/M at the end.
    for k in range(N):
        out[k] = x[N + k]
        out[N + k] = 0.0

    y_c = x[0]
    psi_c = x[1]
    phi_c = x[2]
    yd_c = x[N]
    psid_c = x[N + 1]
    phid_c = x[N + 2]
    # The designed track under each body: curvature, cant ratio; the cant deficiency's force.
    kap_c, cant_c = u[6], u[7]
    out[N] -= P[M_C] * (v * v * kap_c - G * cant_c)

    for j in range(2):                        # bogie j+1, s_j = +1, -1
        s_l = l if j == 0 else -l
        b = 3 + 3 * j                         # y_bj, psi_bj, phi_bj at b, b+1, b+2
        y_b = x[b]
        psi_b = x[b + 1]
        phi_b = x[b + 2]
        yd_b = x[N + b]
        psid_b = x[N + b + 1]
        phid_b = x[N + b + 2]
        kap_b, cant_b = u[8 + 2 * j], u[9 + 2 * j]
        out[N + b] -= P[M_B] * (v * v * kap_b - G * cant_b)

        # Secondary lateral, deflection dy_j; F_dj acts along dy_j. The carbody's point l from its
        # centre lies off the track at the bogie by the chord offset l^2 (2 kappa_c + kappa_b) / 6.
        dy = y_c + h_cc * phi_c + s_l * psi_c - y_b + h_cb * phi_b - l * l * (2 * kap_c + kap_b) / 6
        dyd = yd_c + h_cc * phid_c + s_l * psid_c - yd_b + h_cb * phid_b
        f = -k_cy2 * dy - c_cy2 * dyd + u[4 + j]
        out[N] += f
        out[N + 1] += s_l * f
        out[N + 2] += h_cc * f
        out[N + b] -= f
        out[N + b + 2] += h_cb * f
        # Secondary longitudinal springs at +-d_s: a yaw moment; the track turns by
        # (0 - s_l)(kappa_c + kappa_b) / 2 from the bogie to the carbody centre.
        m = -two_ds2 * (k_cx * (psi_c - psi_b - s_l * (kap_c + kap_b) / 2) + c_cx * (psid_c - psid_b))
        out[N + 1] += m
        out[N + b + 1] -= m
        # Secondary vertical springs at +-d_s: a roll moment.
        m = -two_ds2 * (k_cz * (phi_c - phi_b - (cant_c - cant_b)) + c_cz * (phid_c - phid_b))
        out[N + 2] += m
        out[N + b + 2] -= m

        for i in range(2):                    # wheelsets 2j+1 (s_i = +1), 2j+2 (s_i = -1)
            w_idx = 9 + 4 * j + 2 * i         # y_i, psi_i at w_idx, w_idx + 1
            s_a = a if i == 0 else -a
            y = x[w_idx]
            psi = x[w_idx + 1]
            yd = x[N + w_idx]
            psid = x[N + w_idx + 1]
            kap, cant = u[12 + 2 * (2 * j + i)], u[13 + 2 * (2 * j + i)]

            # Primary lateral, deflection dy_i (the chord offset a^2 (2 kappa_b + kappa_i) / 6).
            dy = y_b + s_a * psi_b + h_ob * phi_b - y - a * a * (2 * kap_b + kap) / 6
            dyd = yd_b + s_a * psid_b + h_ob * phid_b - yd
            f = -k_oy2 * dy - c_oy2 * dyd
            out[N + b] += f
            out[N + b + 1] += s_a * f
            out[N + b + 2] += h_ob * f
            fy = -f                           # on the wheelset
            # Primary longitudinal at +-d_o: yaw moment.
            m = -two_do2 * (k_ox * (psi_b - psi - s_a * (kap_b + kap) / 2) + c_ox * (psid_b - psid))
            out[N + b + 1] += m
            mpsi = -m
            # Primary vertical at +-d_o: roll of the bogie (less the wheelset's tied roll).
            m = -two_do2 * (k_oz * (phi_b - roll_y * y - (cant_b - cant)) + c_oz * (phid_b - roll_y * yd))
            out[N + b + 2] += m
            fy -= roll_y * m
            fy -= P[M_O] * (v * v * kap - G * cant)
            spin = psid + v * kap  # the yaw rate in the ground: the track's tangent turns at v kappa

            # Wheel-rail forces, Eq. 14, with saturation factor eps.
            eta = u[2 * j + i]
            wr = y - eta                      # position relative to the rail
            cr_y = kappa * yd * inv_v - psi   # lateral creepage
            cr_x = e * spin * inv_v + lam_r0 * wr  # longitudinal creepage (per e)
            fx_lin = f33 * cr_x
            fy_lin = f11 * cr_y
            f_lin = math.sqrt(fx_lin * fx_lin + fy_lin * fy_lin)
            r = f_lin * inv_muQ
            if r < 3.0:
                eps = 1.0 - r / 3.0 + r * r / 27.0   # F_sat / F_lin, no 0/0 at zero creep
            else:
                eps = muQ / f_lin
            two_eps = 2.0 * eps
            fy += (-two_eps * (fy_lin + f12 * spin * inv_v)
                   - Qw * lam_e * wr + gyro_y * spin)
            if wr > delta:
                fy -= k_fl * (wr - delta)
            elif wr < -delta:
                fy -= k_fl * (wr + delta)
            mpsi += (-two_eps * e * fx_lin + two_eps * f12 * cr_y
                     - gyro * yd - two_eps * f22 * spin * inv_v + e * Qw * lam * psi)
            out[N + w_idx] += fy
            out[N + w_idx + 1] += mpsi

    # Diagonal mass matrix.
    out[N] /= P[M_C]
    out[N + 1] /= P[I_CZ]
    out[N + 2] /= P[I_CX]
    for b in (3, 6):
        out[N + b] /= P[M_B]
        out[N + b + 1] /= P[I_BZ]
        out[N + b + 2] /= P[I_BX]
    for w_idx in (9, 11, 13, 15):
        out[N + w_idx] /= P[M_O]
        out[N + w_idx + 1] /= P[I_OZ]


def relative_difference(a, b):
    """Componentwise |a - b| / max(|a|, |b|), 0 where both are 0."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(a), np.abs(b))
    diff = np.abs(a - b)
    return np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), 0.0)


def max_relative_difference(values, states, speeds, inputs):
    """Largest componentwise relative difference of hand_rhs and generated rhs.

    Parameters
    ----------
    values : dict of str to float
        Parameter values by name (``ParameterSet.values``).
    states : ndarray, shape (k, 34)
    speeds : ndarray, shape (k,)
        [m/s]
    inputs : ndarray, shape (k, 6)

    Returns
    -------
    float
        max over states and components of |hand - generated| / max(|hand|, |generated|).
    """
    from railsim.generated import paper as vehicle
    from railsim.generated.paper import rhs as generated_rhs

    order = _generated_order(vehicle)
    p = np.array([float(values[name]) for name in order])
    P = parameter_vector(values)
    worst = 0.0
    out_gen = np.empty(2 * N)
    out_hand = np.empty(2 * N)
    for x, v, u in zip(states, speeds, inputs):
        generated_rhs(0.0, x, float(v), p, u, out_gen)
        hand_rhs(0.0, x, float(v), P, u, out_hand)
        worst = max(worst, float(relative_difference(out_hand, out_gen).max()))
    return worst


def _generated_order(vehicle):
    import json
    from pathlib import Path
    return json.loads((Path(vehicle.__file__).with_suffix(".json")).read_text())["parameter_vector"]
