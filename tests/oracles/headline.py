"""The headline numbers several tests assert, in one place [km/h unless named otherwise].

They are railsim's own results, each pinned by an independent check in the file named beside it;
a change to the model or the solver that moves one shows in every test that imports it.
"""

# Table 1's car on cones of conicity 0.14: the lowest speed at which an eigenvalue of A crosses
# into the right half-plane (tests/test_hand_derived.py checks A against hand-derived matrices).
LINEAR_CRITICAL = 215.27
# Its nonlinear critical speed by path-following at 0.1 mm flange smoothing: the fold on hopf 2;
# brute force with 120 s runs and a 0.02 km/h bracket gives 209.443 (tests/test_hopf.py).
NONLINEAR_PATH = 209.44
# The car on S1002/UIC60 1:40 at 1435/1360 mm with Hertz-Kalker creep: its linear critical speed,
# the same for the shipped rail and its mirror image drawn the other way round (tests/test_contact_faults.py).
# 145.41 since each wheel's points are the resultants of its semi-Hertzian patch (tread and flange,
# issue 34): about the centre the wheel touches on one wide patch whose load moves between its two
# dips as the wheelset moves: the tables' conicity at the centre (half the slope of delta r) is 0.26,
# the rigid contact point's, at the dip of least gap, 0.11 (EN 15302's equivalent conicity of the pair:
# 0.61 at 0.5 mm, 0.37 at 1 mm). 204.28 with that rigid point (each wheel's forces at its own contact
# point and the creep force's vertical balance), 201.77 with the lever arms e and the knife-edge yaw
# moment before.
S1002_LINEAR_CRITICAL = 145.41
# The equivalent conicity of that pair at 3 mm (EN 15302 Annex B), [-].
S1002_CONICITY_3MM = 0.1836
