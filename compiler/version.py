"""Compiler version, recorded in every IR and manifest."""

COMPILER_VERSION = "0.1.0"
