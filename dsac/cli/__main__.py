"""``python -m dsac.cli ...`` is the ``dsac`` command (as is ``python -m dsac``)."""

from dsac.cli import entry

entry()
