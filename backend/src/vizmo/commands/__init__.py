"""Subcommands of ``vizmo`` that live in modules of their own; each has ``register(commands)``."""
