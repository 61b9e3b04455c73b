import pickle

import lga_cpp
from lga_cpp import NotFittedError, ParseError


def test_version_is_the_package_metadata():
    # One version source: pyproject.toml's, passed to CMake by scikit-build-core.
    from importlib.metadata import version

    assert lga_cpp.__version__ == lga_cpp._core.__version__ == version("lga_cpp")


def test_not_fitted_error_is_sklearn_compatible():
    from sklearn.exceptions import NotFittedError as SkNotFitted

    assert issubclass(NotFittedError, SkNotFitted)
    assert issubclass(NotFittedError, ValueError)


def test_parse_error_pickles_with_location():
    e = pickle.loads(pickle.dumps(ParseError("f.txt:3: bad", "f.txt", 3)))
    assert (e.file, e.line, str(e)) == ("f.txt", 3, "f.txt:3: bad")
