"""The documentation site (docs/, Sphinx with MyST) builds in strict mode: a broken cross-reference,
a docstring that is not valid reStructuredText, a missing page or a command whose --help fails is an
error, not a warning."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]


def test_docs_build_strict_and_hold_every_page(tmp_path):
    out = tmp_path / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           str(ROOT / "docs"), str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for page in ("index", "getting_started", "guide/index", "guide/vehicles", "guide/tracks", "guide/critical_speeds",
                 "guide/studies", "guide/uq", "guide/reference", "validation", "cli", "api", "ARCHITECTURE"):
        assert (out / f"{page}.html").exists(), page
    cli = (out / "cli.html").read_text()
    for option in ("--orbit-search", "--scheduler", "--wheel-load"):  # one option of critical, study, contact-table
        assert option in cli, option
    assert "five_classes.png" in (out / "validation.html").read_text()  # the five-class plot is on the page
    api = (out / "api.html").read_text()
    for name in ("critical_speeds", "ContactTable", "CriticalSpeedOptions", "run_study"):
        assert name in api, name
