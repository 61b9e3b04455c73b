"""
lga_cpp._core: the compiled core of Latent Goal Analysis (Rolf & Asada)
"""
from __future__ import annotations
__all__: list[str] = list()
__version__: str = '0.1.0'
