"""railsim's exceptions, by layer: bad input, an output that cannot be written, a numerical failure.

Every message names the argument or value at fault, what was expected and
the fix, in the terms of the layer that raises it: the library names its
arguments (``speed must be > 0 m/s, got -3.0``), the command line its flags.

- `RailsimInputError` (a ``ValueError``): the caller can fix it. The command
  line exits with status 2.
- `RailsimWarning` (a ``UserWarning``): input that is valid but does nothing, e.g. a parameter in a
  set's file that the vehicle's equations do not use. The command line shows it as one
  ``railsim: warning:`` line on stderr.
- `NumericalError` (a ``RuntimeError``): the input is valid but a method
  could not establish its result (a run diverged, no Hopf point, Newton did
  not converge, no critical speed found). The command line exits with
  status 3. It is never a subclass of the input error.
"""


class RailsimError(Exception):
    """Base of every error railsim raises on purpose."""


class RailsimInputError(RailsimError, ValueError):
    """Bad input from a file, the command line or a call.

    Parameters
    ----------
    message : str
    argument : str, optional
        The argument (or file, or parameter) at fault, in the raising layer's terms.
    """

    def __init__(self, message, argument=None):
        super().__init__(message)
        self.argument = argument

    def __reduce__(self):
        return type(self), (str(self), self.argument)


class RailsimWarning(UserWarning):
    """Valid input that changes nothing (a parameter the vehicle does not use, an option that
    does not apply)."""


class RailsimOutputError(RailsimInputError):
    """An output that cannot be written: an unwritable folder, a directory in its place, a full disk."""


class ParameterError(RailsimInputError):
    """One or more parameter values are missing, unknown or out of range."""

    def __init__(self, problems):
        self.problems = list(problems)
        if len(self.problems) == 1:
            super().__init__(self.problems[0], "params")
        else:
            super().__init__("\n".join([f"{len(self.problems)} problems with the parameters:",
                                        *(f"  - {p}" for p in self.problems)]), "params")

    def __reduce__(self):
        # Rebuilt from its list of problems, so that it survives pickling (sweep workers).
        return type(self), (self.problems,)


class NumericalError(RailsimError, RuntimeError):
    """A method ran on valid input but could not establish its result; ``str`` says why."""


class SimulationFailed(NumericalError):
    """A time response diverged, or its result is not established within its error estimate."""
