"""The type stubs and the module agree: every public name in one exists in the other."""

import ast
import inspect
from pathlib import Path

import ridegen

STUB = Path(ridegen.__file__).with_name("__init__.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    names.add(item.target.id)
            members[node.name] = {n for n in names if not n.startswith("_")}
    return top, members


def test_the_stub_is_shipped_with_py_typed():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_every_public_name_is_in_the_stub_and_at_run_time():
    top, members = stub_names()
    runtime = {n for n in dir(ridegen) if not n.startswith("_") and n != "annotations"}
    runtime -= {n for n in runtime if inspect.ismodule(getattr(ridegen, n))}
    assert top == runtime == set(ridegen.__all__)
    for cls, names in members.items():
        obj = getattr(ridegen, cls)
        public = {n for n in dir(obj) if not n.startswith("_")}
        if issubclass(obj, BaseException):
            # The exception's own attribute; BaseException's (args, with_traceback, …) are
            # not restated in the stub.
            public -= set(dir(BaseException))
            assert names == public | {"diagnostics"}, cls
        else:
            assert names == public, cls
