"""The code's style, as ruff.toml sets it: pycodestyle and pyflakes clean, and a docstring on every public module,
class, method and function of the packages."""
import subprocess
import sys
from pathlib import Path

from conftest import WORKSPACE


def test_ruff_finds_nothing_in_the_packages_and_the_tests():
    ruff = Path(sys.executable).parent / 'ruff'
    done = subprocess.run([str(ruff), 'check', '--no-cache', '--output-format', 'concise', '.'], cwd=WORKSPACE,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
