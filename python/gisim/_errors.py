"""What the package raises: gisim's exit statuses (README.md) as exceptions, each with the command,
its exit status and what gisim said on stderr."""

EXIT_DONE, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2, 64


class GisimError(Exception):
    """A gisim command that did not succeed (or input the package itself refused)."""

    def __init__(self, message, returncode=None, command=None, stderr=""):
        super().__init__(message)
        self.returncode, self.command, self.stderr = returncode, command, stderr


class BadInput(GisimError, ValueError):
    """Exit status 2: bad input (a file, key or value named); nothing ran or was written."""


class UsageError(GisimError, ValueError):
    """Exit status 64: the command line itself (an unknown option, a value outside its choices)."""


class RunFailed(GisimError, RuntimeError):
    """Exit status 1 (the run failed after it started), or a signal's 128 + N."""


def error_for(returncode, command, stderr):
    """The exception for a finished gisim command's exit status and stderr."""
    said = stderr.strip().splitlines()
    message = f"{' '.join(command)}: exit {returncode}" + (f": {said[-1]}" if said else "")
    kind = {EXIT_BAD_INPUT: BadInput, EXIT_USAGE: UsageError}.get(returncode, RunFailed)
    return kind(message, returncode, command, stderr)
