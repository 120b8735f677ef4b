"""The time loops' status codes and method codes, as data (every method and the shooting flow use them)."""

SUCCESS, NOT_FINITE, OUT_OF_RANGE, STEP_TOO_SMALL, TOO_MANY_STEPS = 0, 1, 2, 3, 4
# [rad]: the model's kinematics are linear in the yaw (sin psi = psi, creepages in psi); a wheelset
# yawed further has left them (a wheelset in flange contact yaws about 0.01 rad).
YAW_LIMIT = 0.1
STATUS_TEXT = {
    SUCCESS: "finished",
    NOT_FINITE: "diverged: the state is no longer finite",
    OUT_OF_RANGE: "diverged: a wheelset left the physical range",
    STEP_TOO_SMALL: "failed: the step size fell below the floor",
    TOO_MANY_STEPS: "failed: too many steps",
}
DOPRI5, RK4, ROSENBROCK, DOP853, BDF = 0, 1, 2, 3, 4  # method codes (``railsim.time.simulate.METHODS``)
