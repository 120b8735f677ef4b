"""
Equivalent conicity of S1002 on UIC60 1:40
==========================================

The wheel profile S1002 on the rail UIC60 inclined at 1:40, at the standard
gauge of 1435 mm: the rolling-radius difference of the wheelset against its
lateral displacement, and the equivalent conicity against the amplitude of its
motion by EN 15302 (Annex B, integration; Annex C, linear regression). A gauge
narrowed to 1432 mm shows how the conicity depends on the track.
"""

# %%
# The contact geometry
# --------------------
# `railsim.contact_geometry` places the wheelset on the rails for every lateral
# displacement y in [-15, 15] mm and returns the rolling radii, their difference
# Δr = r_left - r_right, contact angles and contact points.

import matplotlib.pyplot as plt
import numpy as np

import railsim

geometry = railsim.contact_geometry("S1002", "UIC60-1:40")
narrow = railsim.contact_geometry("S1002", "UIC60-1:40", gauge=1.432)
y_mm = 1e3 * geometry.y
print(f"{y_mm.size} positions, y from {y_mm[0]:g} to {y_mm[-1]:g} mm")
print(f"half the distance between the contact points: e0 = {1e3 * geometry.e0:.2f} mm")
for g, gauge in ((geometry, "1435 mm"), (narrow, "1432 mm")):
    left = sorted(y for y in g.summary()["jump_y_mm"] if y > 0)  # a jump flags neighbouring y
    jumps = [y for k, y in enumerate(left) if k == 0 or y - left[k - 1] > 0.06]
    print(f"{gauge}: the contact point jumps at y = {', '.join(f'{y:.2f}' for y in jumps)} mm; "
          f"flange contact from y = {g.summary()['flange_contact_from_y_mm']:g} mm")

# %%
# Equivalent conicity against amplitude
# -------------------------------------
# `railsim.equivalent_conicity` takes the Δr table; the integration method
# also uses e0 and the nominal rolling radius.

amplitudes = np.arange(0.5, 8.01, 0.25) * 1e-3


def conicity(g, method="integration"):
    return railsim.equivalent_conicity(g.y, g.delta_r, amplitudes, method=method,
                                       e0=g.e0, r0=g.radius)


curves = {
    "1435 mm, integration": conicity(geometry),
    "1435 mm, regression": conicity(geometry, "regression"),
    "1432 mm, integration": conicity(narrow),
}
for name, curve in curves.items():
    print(f"{name}: tan(gamma_e) at 3 mm = {curve.at(0.003):.4f}")

# %%
# The figure
# ----------
# Left: Δr against y; it jumps where the contact point leaps across the wheel's
# profile. Right: the conicity against amplitude. At 1435 mm it falls as the
# amplitude grows, then rises steeply once the motion reaches the large jumps; at
# 1432 mm the jumps, and the rise, come at smaller amplitudes.

fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
for g, label in ((geometry, "gauge 1435 mm"), (narrow, "gauge 1432 mm")):
    ax_r.plot(1e3 * g.y, 1e3 * g.delta_r, label=label)
ax_r.set_xlabel("lateral displacement y [mm]")
ax_r.set_ylabel("Δr = r_left - r_right [mm]")
ax_r.grid(alpha=0.3)
ax_r.legend()
for (name, curve), style in zip(curves.items(), ("C0-", "C0--", "C1-")):
    ax_c.plot(1e3 * curve.amplitude, curve.conicity, style, label=name)
ax_c.axvline(3.0, color="0.6", lw=0.8, ls=":")
ax_c.set_xlabel("amplitude [mm]")
ax_c.set_ylabel("equivalent conicity tan(γe)")
ax_c.grid(alpha=0.3)
ax_c.legend()
fig.suptitle("S1002 on UIC60 1:40 (EN 15302)")
