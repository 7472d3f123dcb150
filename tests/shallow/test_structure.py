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


# -- one compiled specialisation per kernel function (compile time) ----------------------------
def compiled_calls():
    """(callee, inline callee?, argument kinds) of every call between compiled functions.

    A kind is the constant's repr for a literal int or bool argument (numba types
    it as a literal and compiles a specialisation for it), else "runtime".
    """
    decorated = {}
    bodies = []
    for module in COMPILED:
        path = PACKAGE / (module.replace(".", "/") + ".py")
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.FunctionDef):
                continue
            for dec in node.decorator_list:
                if isinstance(dec, ast.Call) and getattr(dec.func, "id", None) in ("njit",
                                                                                  "compiled"):
                    inline = any((k.arg == "inline" and getattr(k.value, "value", None) == "always")
                                 or (k.arg == "forceinline" and getattr(k.value, "value", None))
                                 for k in dec.keywords)
                    decorated[node.name] = inline
                    bodies.append(node)
    for body in bodies:
        for call in ast.walk(body):
            if isinstance(call, ast.Call) and getattr(call.func, "id", None) in decorated:
                kinds = tuple(repr(a.value) if isinstance(a, ast.Constant)
                              and isinstance(a.value, (bool, int)) else "runtime"
                              for a in call.args)
                yield call.func.id, decorated[call.func.id], kinds


def mixed_literals(calls):
    """{callee: positions} where call sites pass different literals, or a literal and a
    runtime value: each distinct literal is one more compiled specialisation (an inline
    callee's body is typed once per literal and passes it on)."""
    seen = {}
    for name, _, kinds in calls:
        for i, kind in enumerate(kinds):
            seen.setdefault((name, i), set()).add(kind)
    out = {}
    for (name, i), kinds in seen.items():
        if len(kinds) > 1 and kinds != {"runtime"}:
            out.setdefault(name, []).append(i)
    return out


def test_the_literal_check_can_fail():
    calls = [("settle", False, ("runtime", "True")), ("settle", False, ("runtime", "False")),
             ("_face", False, ("0",)), ("_face", False, ("runtime",)), ("fill", False, ("False",))]
    assert mixed_literals(calls) == {"settle": [1], "_face": [0]}


def test_no_compiled_function_is_specialised_on_a_literal_more_than_once():
    """A literal True/False or int argument compiles its own copy of the callee: settle
    (True at first order, False in MUSCL), _face (face 0 against j) and Roe (the entropy
    fix True/False) were each compiled twice, a third of the compile time. Issue 14."""
    calls = list(compiled_calls())
    assert {"settle", "_face", "roe_flux_cells", "face_fluxes"} <= {c[0] for c in calls}
    assert mixed_literals(calls) == {}


@pytest.mark.slow
def test_the_report_numerics_compile_each_kernel_function_once(tmp_path):
    """In a fresh numba cache, the report's two numerics (MUSCL-MC and the paper's first
    order) and its scenes (axisymmetric, no rain, mu(I)) compile one signature per
    dispatcher (a second one would be compiled, and paid for, in every fresh clone)."""
    import json
    import os
    import subprocess
    import sys
    code = (
        "import json, numba, sys\n"
        "import shallow\n"
        "from shallow.effects import InertialFriction\n"
        "from shallow.problems.column import solve_column\n"
        "from compare.accuracy import ACCURATE, PAPER\n"
        "for p in (dict(aspect=2.0, cells=50), dict(aspect=2.0, cells=50, geometry='axisymmetric'),\n"
        "          dict(aspect=2.0, cells=50, rain=False),\n"
        "          dict(aspect=2.0, cells=50, friction=InertialFriction(0.3, 0.6, 0.279, 0.05))):\n"
        "    for n in (ACCURATE.numerics, PAPER.numerics):\n"
        "        solve_column(p, n)\n"
        "out = {}\n"
        "for name, m in list(sys.modules.items()):\n"
        "    if name.startswith('shallow'):\n"
        "        for k, v in vars(m).items():\n"
        "            if isinstance(v, numba.core.registry.CPUDispatcher) and v.py_func.__module__ == name:\n"
        "                out[name + '.' + k] = len(v.signatures)\n"
        "for order, loop in shallow.loop.LOOPS.items():\n"
        "    out['shallow.loop.LOOPS[%d]' % order] = len(loop.signatures)\n"
        "print(json.dumps(out))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True)
    counts = json.loads(done.stdout.strip().splitlines()[-1])
    assert counts["shallow.loop.LOOPS[1]"] == counts["shallow.loop.LOOPS[2]"] == 1
    assert sum(counts.values()) >= 30                  # the loop's callees were compiled here
    assert {k: v for k, v in counts.items() if v > 1} == {}
