"""The one base class of the errors that mean bad input (a bad file, option or condition).

Every error the package raises because of what the user gave it, a model file, an aircraft
folder, a spec, a batch file, a command-line option, a flight condition the model cannot be
built or trimmed at, derives from :class:`InputError`. The command line (``cli.main``) turns
exactly these into one line on stderr and exit status 2; anything else is a bug and shows as
one (a traceback, exit status 1).

Examples
--------
>>> from aeroelastic_jsbsim.errors import InputError
>>> from aeroelastic_jsbsim.model.modal import ModelError
>>> issubclass(ModelError, InputError) and issubclass(InputError, ValueError)
True
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: the message names the file, array, option or property and what is wrong."""


class InputKeyError(InputError, KeyError):
    """A name that is not there (an input, output, state or key), with the names that are.

    A ``KeyError`` too, so that ``except KeyError`` around a look-up keeps working; ``str``
    gives the message itself, without the quotes ``KeyError`` adds.
    """

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


__all__ = ["InputError", "InputKeyError"]
