"""The ``mountopt`` command (:func:`main`)."""

from mountopt.cli.main import main

__all__ = ["main"]
