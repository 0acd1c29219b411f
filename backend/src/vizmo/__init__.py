"""Vizmo Web: motion-planning problems, roadmaps and paths, seen and edited.

The package is split into pure domain code (``model``, ``formats``, ``kinematics``,
``collision``) that runs without a server, and the service built on top of it.
"""

__version__ = "0.1.0"
