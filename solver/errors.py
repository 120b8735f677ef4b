"""Errors a user can fix: each message names the value, what was expected and the fix."""


class RailsimInputError(ValueError):
    """Bad input from a file, the command line or a call (exit status 2 in the CLI)."""


class RailsimOutputError(RailsimInputError):
    """An output that cannot be written: an unwritable folder, a directory in its place, a full disk."""


class ParameterError(RailsimInputError):
    """One or more parameter values are missing, unknown or out of range."""

    def __init__(self, problems):
        self.problems = list(problems)
        if len(self.problems) == 1:
            super().__init__(self.problems[0])
        else:
            super().__init__("\n".join([f"{len(self.problems)} problems with the parameters:",
                                        *(f"  - {p}" for p in self.problems)]))

    def __reduce__(self):
        # Rebuilt from its list of problems, so that it survives pickling (sweep workers).
        return type(self), (self.problems,)
