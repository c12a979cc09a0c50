"""drake_vs: visual servo control (Chaumette, Hutchinson & Corke) as Drake systems.

Layers, imports going downward only: ``spatial`` and ``camera_model`` (math),
``features``, ``interaction``, ``control`` (methods, plain numpy), ``systems``
(LeafSystems over the methods), ``drake_vs.diagrams`` (closed loops and the CLI).
"""

__version__ = "0.1.0"
