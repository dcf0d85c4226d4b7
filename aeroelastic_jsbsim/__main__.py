"""``python -m aeroelastic_jsbsim``: the command line (:mod:`aeroelastic_jsbsim.cli`)."""

import sys

from aeroelastic_jsbsim.cli import main

sys.exit(main())
