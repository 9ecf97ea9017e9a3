"""`python -m dsac ...` is the `dsac` command."""

from dsac.cli import entry

entry()
