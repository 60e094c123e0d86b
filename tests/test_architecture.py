"""The package's architecture is enforced, not just drawn: layers, module counts, the README's map."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the repository folders that the build maps into the crane_rl namespace (pyproject.toml package-dir)
MAPPED = {"envs": "envs", "baselines": "baselines", "configs": "configs"}


def _installed_layout(tmp_path: Path) -> Path:
    """The source tree arranged as a regular install nests it (envs/ -> crane_rl/envs, ...).

    import-linter finds modules by walking the root package's folder, so it cannot see envs/ and
    baselines/ where they live in a checkout.
    """
    package = tmp_path / "crane_rl"
    shutil.copytree(ROOT / "crane_rl", package, ignore=shutil.ignore_patterns("__pycache__"))
    for folder, name in MAPPED.items():
        shutil.copytree(ROOT / folder, package / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def test_import_layers_contract(tmp_path):
    """pyproject.toml's import-linter contracts (the layers, no pybullet scenes below the envs) hold."""
    lint_imports = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    assert lint_imports, "import-linter is a test dependency (pip install '.[test]')"
    tree = _installed_layout(tmp_path)
    out = subprocess.run(
        [lint_imports, "--no-cache"],
        cwd=tree,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert "broken" not in out.stdout.lower().replace("0 broken", "")


def test_package_is_layered_into_subpackages():
    """crane_rl/ holds at most 6 top-level modules besides __init__.py and at least 4 subpackages."""
    modules = [p.name for p in (ROOT / "crane_rl").glob("*.py") if p.name != "__init__.py"]
    subpackages = [p.name for p in (ROOT / "crane_rl").iterdir() if (p / "__init__.py").is_file()]
    assert len(modules) <= 6, modules
    assert len(subpackages) >= 4, subpackages


def _all_modules() -> list[str]:
    """Every module of the distribution, as a path relative to the repository root."""
    found = []
    for top in ("crane_rl", *[f for f in MAPPED if f != "configs"]):
        for path in sorted((ROOT / top).rglob("*.py")):
            if path.name != "__init__.py" and "__pycache__" not in path.parts:
                found.append(path.relative_to(ROOT).as_posix())
    return found


def test_readme_layout_names_every_module():
    """The README's layout section is the map of the package: every module is on it."""
    readme = (ROOT / "README.md").read_text()
    match = re.search(r"^## Layout\n(.*?)(?=^## )", readme, flags=re.S | re.M)
    assert match, "README.md has no '## Layout' section"
    layout = match.group(1)
    missing = []
    for module in _all_modules():
        folder, _, name = module.rpartition("/")
        # a module is on the map if the section names its file under its folder's row
        if f"`{module}`" not in layout and not re.search(rf"`{re.escape(folder)}/`[^\n]*`{re.escape(name)}`", layout):
            missing.append(module)
    assert not missing, f"modules missing from README.md's Layout section: {missing}"


def _pyproject() -> dict:
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _local_imports(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, module) of every import inside a function or class body."""
    found = []
    for scope in ast.walk(tree):
        if isinstance(scope, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            for node in ast.walk(scope):
                if isinstance(node, ast.ImportFrom) and node.module:
                    found.append((node.lineno, node.module))
                elif isinstance(node, ast.Import):
                    found += [(node.lineno, alias.name) for alias in node.names]
    return found


@pytest.mark.parametrize("folder", ["crane_rl", "envs", "baselines"])
def test_no_function_local_project_imports(folder):
    """No function-local imports of crane_rl modules, except the ones ruff's PLC0415 lets through too
    (pyproject.toml's banned-module-level-imports: the optional `rl` stack is imported where used)."""
    lazy = _pyproject()["tool"]["ruff"]["lint"]["flake8-tidy-imports"]["banned-module-level-imports"]
    offenders = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        for number, module in _local_imports(ast.parse(path.read_text())):
            if module.split(".")[0] == "crane_rl" and module not in lazy:
                offenders.append(f"{path.relative_to(ROOT)}:{number}: {module}")
    assert not offenders, "\n".join(offenders)


def test_every_subpackage_is_shipped():
    """pyproject.toml lists packages by hand (three are mapped from other folders): none is forgotten."""
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {"crane_rl"} | {
        "crane_rl." + p.parent.relative_to(ROOT / "crane_rl").as_posix().replace("/", ".")
        for p in (ROOT / "crane_rl").rglob("__init__.py")
        if p.parent != ROOT / "crane_rl"
    }
    found |= {f"crane_rl.{name}" for name in MAPPED.values()}
    assert found <= listed, f"packages missing from pyproject.toml: {sorted(found - listed)}"


@pytest.mark.parametrize("command", [["check", "."], ["format", "--check", "."]], ids=["lint", "format"])
def test_ruff_clean(command):
    """ruff (lint, including PLC0415 against function-local imports, and format) is clean under pyproject.toml."""
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    assert ruff, "ruff is a test dependency (pip install '.[test]')"
    out = subprocess.run([ruff, *command], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
