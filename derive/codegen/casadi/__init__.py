"""The CasADi backend: the model as serialised SX Functions, with derivatives."""
from .functions import load, model_functions, render, serialize

__all__ = ["load", "model_functions", "render", "serialize"]
