"""The package's layers (pyproject.toml, [tool.importlinter]): one-way imports from the
command line down to the kernels, nothing outside ``squeal_cli.cli`` imports it, and no
import cycle between the modules of any package. Checked with import-linter on the tree
as it is, and on a copy with each kind of defect put in, which must fail."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _lint(tree: Path) -> subprocess.CompletedProcess:
    """Run lint-imports on the package in ``tree`` with the project's contracts."""
    env = {"PYTHONPATH": str(tree), "PATH": str(Path(sys.executable).parent)}
    return subprocess.run([sys.executable, "-c", "from importlinter.cli import lint_imports_command;"
                           "lint_imports_command()", "--no-cache", "--no-logo",
                           str(ROOT / "pyproject.toml")],
                          cwd=tree, env=env, capture_output=True, text=True, timeout=300)


def test_the_package_keeps_its_layer_contracts():
    result = _lint(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "3 kept, 0 broken" in result.stdout


@pytest.fixture(scope="module")
def copy_of_package(tmp_path_factory):
    tree = tmp_path_factory.mktemp("tree")
    shutil.copytree(ROOT / "squeal_cli", tree / "squeal_cli",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return tree


DEFECTS = {
    # the library importing the command line (report/points.py once took --set parsing from it)
    "library imports the CLI": ("report/page.py", "import squeal_cli.cli.options\n",
                                "only the command line imports the command line BROKEN"),
    # a lower layer importing a higher one
    "physics imports the sweep": ("contact/hertz.py", "import squeal_cli.sweep.records\n",
                                  "one-way layers BROKEN"),
    # two modules of one package importing each other (sweep/runner.py and store.py once did)
    "cycle in a package": ("sweep/records.py", "import squeal_cli.sweep.store\n",
                           "no import cycles between the modules of any package BROKEN"),
    "cycle in the CLI": ("cli/options.py", "import squeal_cli.cli.sweep\n",
                         "no import cycles between the modules of any package BROKEN"),
}


@pytest.mark.parametrize("defect", sorted(DEFECTS))
def test_the_contracts_catch_each_kind_of_defect(copy_of_package, defect):
    module, line, broken = DEFECTS[defect]
    path = copy_of_package / "squeal_cli" / module
    original = path.read_text(encoding="utf-8")
    path.write_text(original + line, encoding="utf-8")
    try:
        result = _lint(copy_of_package)
    finally:
        path.write_text(original, encoding="utf-8")
    assert result.returncode != 0, result.stdout
    assert broken in result.stdout, result.stdout


def test_every_listed_command_loads_under_its_name():
    from click import Command

    from squeal_cli.cli import COMMANDS, main
    for name in COMMANDS:
        command = main.get_command(None, name)
        assert isinstance(command, Command) and command.name == name, name


HELP_IMPORTS = """
import sys
from squeal_cli.cli import main
try:
    main([sys.argv[1], "--help"] if len(sys.argv) > 1 else ["--help"])
except SystemExit:
    pass
print(sorted(m for m in sys.modules if m.startswith(("squeal_cli.", "numba", "scipy", "h5py",
                                                      "matplotlib", "pandas", "dask", "joblib"))))
"""


def test_help_loads_no_library_and_validate_no_sweep_engine():
    """``squeal --help`` lists the commands without importing the library; ``squeal
    validate`` loads the planner but not the time domain, sweep engine or report."""
    def imported(*args):
        out = subprocess.run([sys.executable, "-c", HELP_IMPORTS, *args], capture_output=True,
                             text=True, check=True, timeout=300).stdout
        return set(eval(out.strip().splitlines()[-1]))
    listed = imported()
    assert listed <= {"squeal_cli.cli"}, listed
    validate = imported("validate")
    assert "squeal_cli.plan" in validate
    assert not validate & {"squeal_cli.sweep.runner", "squeal_cli.analysis.timedomain",
                           "squeal_cli.report.build", "matplotlib", "dask", "joblib"}, validate


WORKER_IMPORTS = """
import sys
import squeal_cli.sweep.runner
print(sorted(m for m in sys.modules if m.startswith(("scipy.signal", "scipy.stats",
                                                      "matplotlib"))))
"""


def test_a_sweep_worker_imports_no_signal_statistics_or_plotting_library():
    """What a sweep process imports to run points leaves out scipy.signal (and the
    scipy.stats it pulls in) and matplotlib: about half a second per worker process."""
    out = subprocess.run([sys.executable, "-c", WORKER_IMPORTS], capture_output=True,
                         text=True, check=True, timeout=300).stdout
    assert eval(out.strip().splitlines()[-1]) == []
