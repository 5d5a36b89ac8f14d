"""Exceptions of the verifier layer; every one is a ``ValueError`` that names its cause."""

from __future__ import annotations


class VerifyError(ValueError):
    """Root of every error the verifier raises: bad input, named by file, signal, line or time."""
