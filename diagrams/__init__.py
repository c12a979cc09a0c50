"""Complete closed loops (layer 5), one module a scenario, and the registry the
command line dispatches on (the ``diagram:`` field of a scenario YAML)."""

DIAGRAMS = {
    "free_camera": "drake_vs.diagrams.free_camera",
    "arm_ibvs": "drake_vs.diagrams.arm_ibvs",
}
