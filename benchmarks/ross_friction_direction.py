"""Which way ROSS's rub friction pushes, around the contact circle (needs the extra: pip install 'rotorrub[ross]').

Evaluates ROSS's own ``Rubbing.compute_rubbing_force`` (``ross.faults.rubbing``)
on the issue's case (``rotor_example_with_damping()``, node 12, clearance
7.95e-5 m, k = 1.1e6 N/m, μ = 0.3, 1200 rpm) with the node held at 1.2 ×
the clearance, at rest, at 16 angles, and prints the normal and tangential
components (tangential: + along the spin, x → y). A Coulomb friction opposing
the slip of the spinning surface is −μN at every angle; ROSS's, built from
component-wise absolute values of the normal force, changes sign with the
quadrant and averages to zero, so it cannot drive friction-induced backward
whirl. rotorrub's (MODEL.md §2) for comparison: −μN·sign(v_rel) everywhere.

    python benchmarks/ross_friction_direction.py
"""

from __future__ import annotations

import math

import numpy as np


def main() -> int:
    import ross
    from ross.faults.rubbing import Rubbing

    from rotorrub.bridges.ross import friction_around_circle

    rotor = ross.rotor_example_with_damping()
    clearance, k, mu = 7.95e-5, 1.1e6, 0.3
    rub = Rubbing(rotor, n=12, distance=clearance, contact_stiffness=k, contact_damping=40, friction_coeff=mu)
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    rows = friction_around_circle(rub, 1.2 * clearance, angles, 1200 * math.pi / 30)
    normal = k * 0.2 * clearance
    print(f"node at 1.2 × clearance, at rest; elastic normal force kδ = {normal:.3f} N, μ kδ = {mu * normal:.3f} N\n")
    print("| angle [deg] | ROSS normal [N] | ROSS tangential [N] | rotorrub tangential [N] |")
    print("|---|---|---|---|")
    for a, n, t in rows:
        print(f"| {math.degrees(a):5.1f} | {n:7.3f} | {t:+7.3f} | {-mu * normal:+7.3f} |")
    print(f"\nmean tangential over the circle: ROSS {rows[:, 2].mean():+.3e} N, rotorrub {-mu * normal:+.3f} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
