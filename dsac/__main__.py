"""`python -m dsac ...` is the `dsac` command."""

import sys

from dsac.cli import main

sys.exit(main())
