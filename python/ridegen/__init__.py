"""ridegen — vehicle ride models from YAML, from Python.

A model file is loaded and its equations of motion derived exactly once
(``ridegen.load``); the analyses then run in Rust, on the same library calls as
the ``ridegen`` command line, and return NumPy arrays and plain dicts. A dict
that mirrors a ``--format json`` document of the command line (``modes``,
``static``, ``response``, ``study``, ``diff``) is that document, built by the
same code::

    import ridegen
    m = ridegen.load("models/tractor_semitrailer.yaml", set={"m_s": 17790})
    m.coordinates            # ['z_s', 'theta_s', ...]
    m.matrices()["K"]        # numpy array, N x N
    m.response(road="iso8608:B", speed_kmh=50)["outputs"]
    H = m.frequency_response(numpy.linspace(0.5, 20, 100))   # (F, outputs, inputs)

Errors in a model or study file raise ``ridegen.ModelError`` (a ``ValueError``)
whose ``diagnostics`` are located (file, line, column, key path, hint).
See docs/python.md.
"""

from ridegen._ridegen import Diagnostic, Model, ModelError, diff, load, study

__all__ = ["Diagnostic", "Model", "ModelError", "diff", "load", "study"]
