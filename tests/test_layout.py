"""The architecture, checked: imports go only downward through the layers, no module imports
another's private names, and every public name has a docstring."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "morph"
#: Each layer may import from its own and the earlier ones only (one folder or module each).
LAYERS = ["errors", "types", "machine", "output", "manifolds", "curves", "geometry", "io",
          "morphs", "analysis", "export", "render", "paper", "cli"]
SUBPACKAGES = ["morph", "morph.manifolds", "morph.curves", "morph.geometry", "morph.io",
               "morph.morphs", "morph.analysis", "morph.export", "morph.render", "morph.paper"]


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        name = ".".join(rel.parts)
        yield name.removesuffix(".__init__"), path


def layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def imports(module: str, path: Path):
    """(imported module, names) for every import in the file, relative ones resolved."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield target, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


def test_every_module_is_in_a_layer():
    orphans = [m for m, _ in modules() if m != "morph" and layer(m) is None]
    assert not orphans, f"modules in no layer: {orphans}"


def test_no_import_cycles():
    """Imports anywhere in a file (lazy ones in functions included) form no cycle."""
    names = {m for m, _ in modules()}
    graph = {}
    for module, path in modules():
        deps = set()
        for target, imported in imports(module, path):
            for t in [target] + [f"{target}.{n}" for n in imported]:
                if t in names and t != module:
                    deps.add(t)
        # a package's modules are reached through it, not a dependency on it
        graph[module] = {d for d in deps if not module.startswith(d + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycle = stack[stack.index(d):] + [d]
                pytest.fail(f"import cycle: {' -> '.join(cycle)}")
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


@pytest.mark.parametrize(("module", "path"), list(modules()), ids=[m for m, _ in modules()])
def test_imports_go_down_the_layers(module, path):
    mine = layer(module)
    for target, names in imports(module, path):
        if not target.startswith("morph"):
            continue
        theirs = layer(target)
        if mine is not None and theirs is not None:
            assert theirs <= mine, f"{module} (layer {LAYERS[mine]}) imports {target}"
        if target != module:
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            assert not private, f"{module} imports private {private} from {target}"


@pytest.mark.parametrize("package", SUBPACKAGES)
def test_public_names_have_docstrings(package):
    mod = importlib.import_module(package)
    missing = []
    for name in mod.__all__:
        obj = getattr(mod, name)
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        if not inspect.getdoc(obj):
            missing.append(name)
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not callable(member):
                    continue
                if not inspect.getdoc(member):
                    missing.append(f"{name}.{attr}")
    assert not missing, f"{package}: no docstring for {missing}"


def test_package_data_is_declared():
    from morph import example_keyframes

    for name in ("tube", "starfish"):
        assert len(example_keyframes(name)) >= 4
    text = (PACKAGE.parent / "pyproject.toml").read_text()
    assert '"morph.example_meshes" = "meshes"' in text and '"*/*.ply"' in text
    assert (PACKAGE / "py.typed").exists()


@pytest.mark.parametrize("package", SUBPACKAGES + ["morph.output"])
def test_numpydoc_sections(package):
    """Functions with parameters document them; classes their parameters or attributes."""
    mod = importlib.import_module(package)
    missing = []
    for name in mod.__all__:
        obj = getattr(mod, name)
        doc = inspect.getdoc(obj) or ""
        if inspect.isfunction(obj):
            if inspect.signature(obj).parameters and "Parameters\n---" not in doc:
                missing.append(name)
        elif inspect.isclass(obj) and not issubclass(obj, BaseException):
            init = vars(obj).get("__init__")
            takes = init is not None and len(inspect.signature(init).parameters) > 1
            if (takes or "__dataclass_fields__" in vars(obj)) and not (
                    "Parameters\n---" in doc or "Attributes\n---" in doc):
                missing.append(name)
    assert not missing, f"{package}: no Parameters/Attributes section for {missing}"


def test_importing_morph_leaves_the_environment_alone():
    """VTK's window class is chosen only while morph makes a plotter, never at import."""
    import os
    import subprocess
    import sys

    code = ("import os; import morph, morph.render, morph.cli; "
            "print('VTK_DEFAULT_OPENGL_WINDOW' in os.environ)")
    env = {k: v for k, v in os.environ.items() if k != "VTK_DEFAULT_OPENGL_WINDOW"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True).stdout
    assert out.strip() == "False"
