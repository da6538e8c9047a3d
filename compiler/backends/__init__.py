"""Compiler backends: artifacts generated from the domain IR (prompt templates, decoding grammar, rewards...)."""
