"""Butcher tableaux: the Dormand–Prince 8(5,3) pair (DOP853) and 5(4) pair (DOPRI5), as data.

Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
§II.10: twelve stages, order 8, with a 5th- and a 3rd-order embedded estimate
combined into one error measure (the FSAL stage ``f(t+h, y_new)`` is the
thirteenth, with zero weight in both). Three more stages and the matrix ``D``
give the continuous extension of order 7 (HNW I, §II.6; Hairer's ``dop853.f``
``CONTD8``), used only to locate switching points inside a step.

The coefficients are the doubles of SciPy's implementation of the same methods
(``scipy.integrate``'s DOP853 and RK45), written here once with ``repr`` (which
reads back to the same double), so that importing the solver does not import
SciPy. ``tests/solver/test_tableau.py`` checks them bit for bit against SciPy's
and checks the order conditions that pin them down.

``A`` is ``16 × 16``: rows 0–11 the method, row 12 the FSAL stage (the weights
``B``), rows 13–15 the dense-output stages. ``C`` has the 16 nodes.

The integrator also uses the Dormand–Prince 5(4) pair (HNW I, §II.5, Table 5.2;
the method of MATLAB's ode45 and SciPy's RK45) for steps whose length is
forced far below what DOP853 would take — landing on closely spaced samples,
or redoing a step to end on a switching point — where its 6 evaluations a
step, under its own error control, cost half of DOP853's 12. ``DP5_*`` are
its coefficients: 7 stages, the last at the new solution (FSAL), ``DP5_E`` the
difference of the 5th- and 4th-order weights, ``DP5_P`` the free 4th-order
continuous extension (Shampine 1986).
"""

from __future__ import annotations

import numpy as np

N_STAGES = 12  # stages of one step (the FSAL evaluation is extra)
N_DENSE_STAGES = 16  # with the FSAL stage and the three dense-output stages
ORDER = 8
ERROR_ORDER = 7  # exponent of the step-size controller is -1/(ERROR_ORDER + 1)
DENSE_ORDER = 7

DP5_N_STAGES = 6  # stages of one step; the 7th is the FSAL evaluation at the new solution
DP5_ORDER = 5
DP5_ERROR_ORDER = 4


def _array(*values: float) -> np.ndarray:
    return np.array(values, dtype=np.float64)


def _lower(rows, n: int) -> np.ndarray:
    """The ``n × n`` strictly lower-triangular matrix whose row ``s`` starts with ``rows[s]``."""
    out = np.zeros((n, n))
    for s, row in enumerate(rows):
        out[s, : len(row)] = row
    return out


# ---------------------------------------------------------------- DOP853

_A_ROWS = (  # a[s, :s]: stage s from the stages before it; row 12 (FSAL) holds the weights B
    (),  # 0
    (0.05260015195876773,),  # 1
    (0.0197250569845379, 0.0591751709536137),  # 2
    (0.02958758547680685, 0.0, 0.08876275643042054),  # 3
    (0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792),  # 4
    (0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242),  # 5
    (0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125),  # 6
    (  # 7
        0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328, -0.015319437748624402,
        0.008273789163814023,
    ),
    (  # 8
        0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726, 27.59209969944671,
        20.154067550477894, -43.48988418106996,
    ),
    (  # 9
        0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843, 21.230051448181193,
        15.279233632882423, -33.28821096898486, -0.020331201708508627,
    ),
    (  # 10
        -0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295, -8.149787010746927,
        -18.52006565999696, 22.739487099350505, 2.4936055526796523, -3.0467644718982196,
    ),
    (  # 11
        2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625, -17.9589318631188,
        27.94888452941996, -2.8589982771350235, -8.87285693353063, 12.360567175794303, 0.6433927460157636,
    ),
    (  # 12
        0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585,
        0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259,
    ),
    (  # 13
        0.056167502283047954, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25350021021662483, -0.2462390374708025,
        -0.12419142326381637, 0.15329179827876568, 0.00820105229563469, 0.007567897660545699, -0.008298,
    ),
    (  # 14
        0.03183464816350214, 0.0, 0.0, 0.0, 0.0, 0.028300909672366776, 0.053541988307438566,
        -0.05492374857139099, 0.0, 0.0, -0.00010834732869724932, 0.0003825710908356584,
        -0.00034046500868740456, 0.1413124436746325,
    ),
    (  # 15
        -0.42889630158379194, 0.0, 0.0, 0.0, 0.0, -4.697621415361164, 7.683421196062599, 4.06898981839711,
        0.3567271874552811, 0.0, 0.0, 0.0, -0.0013990241651590145, 2.9475147891527724, -9.15095847217987,
    ),
)
C = _array(  # the 16 nodes
    0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726, 0.3333333333333333,
    0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0, 1.0, 0.1, 0.2,
    0.7777777777777778,
)
E5 = _array(  # 5th-order error weights, stages 0..11 and FSAL
    0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502, 1.6643771824549864,
    -0.35032884874997366, 0.3341791187130175, 0.08192320648511571, -0.022355307863886294, 0.0,
)
E3 = _array(  # 3rd-order error weights
    -0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585,
    -0.4226823213237919, -0.1521609496625161, 0.20136540080403034, 0.02265179219836082, 0.0,
)
_D_ROWS = (  # dense output, 4 rows of 16 stage weights
    (  # 0
        -8.428938276109013, 0.0, 0.0, 0.0, 0.0, 0.5667149535193777, -3.0689499459498917, 2.38466765651207,
        2.117034582445028, -0.871391583777973, 2.2404374302607883, 0.6315787787694688, -0.08899033645133331,
        18.148505520854727, -9.194632392478356, -4.436036387594894,
    ),
    (  # 1
        10.427508642579134, 0.0, 0.0, 0.0, 0.0, 242.28349177525817, 165.20045171727028, -374.5467547226902,
        -22.113666853125306, 7.733432668472264, -30.674084731089398, -9.332130526430229, 15.697238121770845,
        -31.139403219565178, -9.35292435884448, 35.81684148639408,
    ),
    (  # 2
        19.985053242002433, 0.0, 0.0, 0.0, 0.0, -387.0373087493518, -189.17813819516758, 527.8081592054236,
        -11.57390253995963, 6.8812326946963, -1.0006050966910838, 0.7777137798053443, -2.778205752353508,
        -60.19669523126412, 84.32040550667716, 11.99229113618279,
    ),
    (  # 3
        -25.69393346270375, 0.0, 0.0, 0.0, 0.0, -154.18974869023643, -231.5293791760455, 357.6391179106141,
        93.40532418362432, -37.45832313645163, 104.0996495089623, 29.8402934266605, -43.53345659001114,
        96.32455395918828, -39.17726167561544, -149.72683625798564,
    ),
)

A = _lower(_A_ROWS, N_DENSE_STAGES)  # (16, 16)
B = np.ascontiguousarray(A[N_STAGES, :N_STAGES])  # (12,) the weights
D = np.array(_D_ROWS, dtype=np.float64)  # (4, 16) dense-output coefficients

# ---------------------------------------------------------------- DOPRI5

_DP5_A_ROWS = (  # a[s, :s]; row 6 (FSAL) holds the weights DP5_B
    (),  # 0
    (0.2,),  # 1
    (0.075, 0.225),  # 2
    (0.9777777777777777, -3.7333333333333334, 3.5555555555555554),  # 3
    (2.9525986892242035, -11.595793324188385, 9.822892851699436, -0.2908093278463649),  # 4
    (2.8462752525252526, -10.757575757575758, 8.906422717743473, 0.2784090909090909, -0.2735313036020583),  # 5
    (  # 6
        0.09114583333333333, 0.0, 0.44923629829290207, 0.6510416666666666, -0.322376179245283,
        0.13095238095238096,
    ),
)
DP5_C = _array(0.0, 0.2, 0.3, 0.8, 0.8888888888888888, 1.0, 1.0)  # the 7 nodes, FSAL included
DP5_E = _array(  # b - b_hat, FSAL stage included
    -0.0012326388888888888, 0.0, 0.0042527702905061394, -0.03697916666666667, 0.05086379716981132,
    -0.0419047619047619, 0.025,
)
_DP5_P_ROWS = (  # dense output: y(t + x h) = y + h sum_k x^(k+1) sum_s P[s, k] k_s
    (1.0, -2.8535800653862835, 3.0717434641059005, -1.1270175653862835),  # 0
    (0.0, 0.0, 0.0, 0.0),  # 1
    (0.0, 4.023133379230305, -6.249321565289, 2.675424484351598),  # 2
    (0.0, -3.7324019615885042, 10.068970589843675, -5.685526961588504),  # 3
    (0.0, 2.5548038301849423, -6.399112377351017, 3.5219323679207912),  # 4
    (0.0, -1.3744241142186024, 3.272657752246729, -1.7672812570757455),  # 5
    (0.0, 1.3824689317781436, -3.764937863556287, 2.382468931778144),  # 6
)

DP5_A = _lower(_DP5_A_ROWS, DP5_N_STAGES + 1)  # (7, 7)
DP5_B = np.ascontiguousarray(DP5_A[DP5_N_STAGES, :DP5_N_STAGES])  # (6,) the weights
DP5_P = np.array(_DP5_P_ROWS, dtype=np.float64)  # (7, 4)

__all__ = [
    "A", "B", "C", "D", "E3", "E5", "N_STAGES", "N_DENSE_STAGES", "ORDER", "ERROR_ORDER", "DENSE_ORDER",
    "DP5_A", "DP5_B", "DP5_C", "DP5_E", "DP5_P", "DP5_N_STAGES", "DP5_ORDER", "DP5_ERROR_ORDER",
]
