"""drake_vs: visual servo control (Chaumette, Hutchinson & Corke) as Drake systems.

Layers, imports going downward only: ``spatial`` and ``camera_model`` (math),
``features``, ``interaction``, ``control`` (methods, plain numpy), ``systems``
(LeafSystems over the methods), ``scenes`` (the arm, the cameras), ``loops`` (the
sensor × scheme × robot composition, the runner and the outputs), ``reporting``,
and ``drake_vs.diagrams`` (one module a closed loop, and the CLI). See
ARCHITECTURE.md.
"""

__all__ = ["__version__"]

__version__ = "0.1.0"
