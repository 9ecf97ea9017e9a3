"""``python -m dsac.cli ...`` is the ``dsac`` command (as is ``python -m dsac``)."""

import sys

from dsac.cli import main

sys.exit(main())
