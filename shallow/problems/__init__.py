"""Problems: small modules that build scenes (as in pyro2)."""
from .column import column_scene, auto_length
from .dambreak import dambreak_scene

SCENES = {"column": column_scene, "dambreak": dambreak_scene}

__all__ = ["SCENES", "column_scene", "dambreak_scene", "auto_length"]
