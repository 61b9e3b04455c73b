"""The result type shared by the experiment drivers and the provenance of a run.

Every driver returns a subclass of :class:`ExperimentResult`: ``to_dict()`` is the JSON-able record
of the run (the content of its JSON file) and ``write(out)`` writes that file atomically plus the
run's figures into ``out`` and returns the paths; ``report()`` is the text the CLI prints. The CLI,
the tests and a notebook use them alike::

    result = run_recommend(RecommendConfig(events=20_000))
    print(result.report())
    result.write("out/recommend")  # {"results": .../results.json, "figure": .../fig3_nctr.png}
"""

from __future__ import annotations

import abc
import json
import os
import platform
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

__all__ = ["ExperimentResult", "jsonable", "versions", "write_json"]


def versions() -> dict:
    """Provenance of a run: the versions of lga_cpp, Python and the numerical libraries, and the platform."""
    import scipy
    import sklearn

    from .. import __version__

    return {
        "lga_cpp": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "scikit-learn": sklearn.__version__,
        "platform": platform.platform(),
    }


def jsonable(x):
    """JSON form of a value: NumPy scalars as Python numbers, None/str/int/float as they are, arrays
    as lists, anything else as its str."""
    if x is None or isinstance(x, (str, int, float)):
        return x
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


def write_json(data: dict, path: str | os.PathLike, indent: int = 1) -> Path:
    """Write `data` as JSON to `path` atomically (a temporary file, then a rename); returns the path."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=indent, default=jsonable))
    os.replace(tmp, path)
    return path


@dataclass
class ExperimentResult(abc.ABC):
    """Base of the drivers' results (a dataclass; the subclasses add the fields of their run)."""

    json_name: ClassVar[str] = "results.json"  # the file write() puts to_dict() in
    json_indent: ClassVar[int] = 1

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """The JSON-able record of the run."""

    @abc.abstractmethod
    def report(self) -> str:
        """The text summary the CLI prints."""

    def write_figures(self, data: dict, out: Path) -> dict[str, Path]:
        """Write the run's figures into `out` (none by default); returns {name: path}."""
        return {}

    def write(self, out: str | os.PathLike, figures: bool = True) -> dict[str, Path]:
        """Write ``to_dict()`` to ``out/<json_name>`` (atomically) and, with `figures`, the figures;
        returns {"results": path, <figure name>: path, ...}."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        data = self.to_dict()
        paths = {"results": write_json(data, out / self.json_name, self.json_indent)}
        if figures:
            paths.update(self.write_figures(data, out))
        return paths
