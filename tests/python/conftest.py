# Shared helpers of the pdmkit Python tests (run by CTest: runtime_install/PythonTests, with
# PYTHONPATH set to the install prefix's site folder).
import os
import pathlib

import pytest


def required_path(variable):
    """A path from the environment that the test cannot do without: missing is a failure."""
    value = os.environ.get(variable)
    if not value or not pathlib.Path(value).exists():
        pytest.fail(f"{variable} is not set to an existing path (CTest sets it)")
    return pathlib.Path(value)
