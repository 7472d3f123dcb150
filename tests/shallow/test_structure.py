"""Structure of the solver's code: few grouped arguments, no reaching into private names.

Issue 12: kernels take a handful of records (shallow.records), not dozens of
positional scalars where a swap fails silently, and the MUSCL scheme uses
only the public pieces of the modules it shares with first order.
"""
import ast
import importlib
import inspect
import pathlib

import pytest

import shallow

PACKAGE = pathlib.Path(shallow.__file__).parent
MAX_PARAMETERS = 12
COMPILED = ("kernel", "muscl", "loop", "passes", "sources", "riemann.faces", "riemann.roe",
            "riemann.hlle", "riemann.states")


def count(args):
    return (len(args.posonlyargs) + len(args.args) + len(args.kwonlyargs)
            + (args.vararg is not None) + (args.kwarg is not None))


def functions():
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                yield str(path.relative_to(PACKAGE)), getattr(node, "name", "<lambda>"), node


def test_the_scan_sees_the_compiled_functions():
    names = {name for _, name, _ in functions()}
    assert {"advance", "first_order_step", "muscl_step", "settle", "face_fluxes"} <= names


@pytest.mark.parametrize("path,name,node", list(functions()),
                         ids=lambda v: v if isinstance(v, str) else "")
def test_no_function_takes_more_than_twelve_parameters(path, name, node):
    assert count(node.args) <= MAX_PARAMETERS, f"{path}:{node.lineno} {name}"


@pytest.mark.parametrize("module", COMPILED)
def test_compiled_functions_take_at_most_twelve_parameters(module):
    """The same bound, read from the jitted dispatchers' own Python functions."""
    mod = importlib.import_module(f"shallow.{module}")
    seen = 0
    for name, obj in vars(mod).items():
        func = getattr(obj, "py_func", None)
        if func is None or func.__module__ != mod.__name__:
            continue
        seen += 1
        assert len(inspect.signature(func).parameters) <= MAX_PARAMETERS, name
    assert seen > 0


def private_uses(source):
    """Private names of *other* modules that ``source`` imports or reads."""
    tree = ast.parse(source)
    modules = set()
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                if alias.name.startswith("_"):
                    found.append(f"from {node.module} import {alias.name}")
                else:
                    modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                modules.add(alias.asname or alias.name.split(".")[0])
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in modules and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            found.append(f"{node.value.id}.{node.attr}")
    return found


def test_the_private_name_check_can_fail():
    assert private_uses("from . import kernel as kn\nkn._rain(1)\n") == ["kn._rain"]
    assert private_uses("from .kernel import _clip\n") == ["from kernel import _clip"]


def test_muscl_uses_no_private_name_of_another_module():
    assert private_uses((PACKAGE / "muscl.py").read_text()) == []
