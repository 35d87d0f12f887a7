"""The built wheel works on its own: installed into a fresh virtual environment outside the
checkout, its ``virbot`` finds its scenes, rules and scripts in the package (virbot_vr/data/)
and runs a command from anywhere.

How the fresh environment gets the dependencies: the wheel is installed with ``--no-deps`` and
the environment reads the project venv's site-packages through one ``.pth`` line. A ``.pth``
line only adds its folder to sys.path, after the fresh environment's own site-packages: the
``.pth`` files inside that folder are not run, so the editable install's finder
(``__editable__.virbot_vr-*.pth``, which would map ``virbot_vr`` to the checkout) never loads,
and ``import virbot_vr`` finds the wheel's copy. The test checks that, rather than trusting it.
The dependencies are the very ones the suite runs against. Installing them afresh instead
(sapien, opencv, clipspy... from the package index) would put about 770 MB on disk every run,
and sapien's GUI opencv-python beside the headless one (tools/bootstrap.sh swaps it), for no
more of the package's own files under test; this environment holds the wheel alone, about 5 MB.

The wheel is built from a copy of the checkout's files (what ``git ls-files`` lists, tracked or
not yet added, the working tree's contents), so the build touches nothing in the checkout
(setuptools writes build/ and *.egg-info beside the sources) and sees what a clean clone would.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DATA_FOLDERS = ("scenes", "fusion", "rules", "scripts_cd", "schemas")


def _copy_sources(target: Path) -> None:
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():  # a file deleted in the working tree but not yet in the index is skipped
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)


def _build_wheel(tmp: Path) -> Path:
    src, dist = tmp / "src", tmp / "dist"
    _copy_sources(src)
    # Build isolation (the default) gets setuptools>=77 from the configured package index.
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(src)],
                   check=True, timeout=300, cwd=tmp)
    (wheel,) = dist.glob("virbot_vr-*.whl")
    return wheel


def _fresh_venv(tmp: Path, wheel: Path) -> Path:
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps",
                    "--no-index", str(wheel)], check=True, timeout=300)
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (Path(site) / "virbot-project-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return venv


def test_the_installed_wheel_runs_a_command_outside_the_checkout(tmp_path: Path) -> None:
    wheel = _build_wheel(tmp_path)
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    for folder in DATA_FOLDERS:
        shipped = {n for n in names if n.startswith(f"virbot_vr/data/{folder}/")}
        tracked = {p for p in (ROOT / folder).rglob("*") if p.is_file()}
        assert shipped and len(shipped) == len(tracked), (folder, sorted(shipped))
    for model in ("means", "variances", "transition_matrices"):  # the speaker-adapted speech model
        assert f"virbot_vr/data/scenes/kitchen/speech/en-us-espeak/{model}" in names

    venv = _fresh_venv(tmp_path, wheel)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # A clean environment: no VIRBOT_HOME, no PYTHONPATH, nothing from the caller's shell.
    env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(tmp_path), "LANG": "C.UTF-8"}

    where = subprocess.run(
        [str(venv / "bin" / "python"), "-c",
         "import sys, virbot_vr.cli, virbot_vr.core.files as f; print(f.project_root()); "
         "print('\\n'.join(m.__file__ for m in list(sys.modules.values()) "
         "if m.__name__.startswith('virbot_vr') and getattr(m, '__file__', None)))"],
        cwd=elsewhere, env=env, capture_output=True, text=True, timeout=120)
    assert where.returncode == 0, where.stderr
    data_root, *modules = where.stdout.splitlines()
    installed = venv / "lib"
    assert Path(data_root).is_relative_to(installed) and Path(data_root).name == "data", data_root
    assert modules and all(Path(m).is_relative_to(installed) for m in modules), modules

    run = subprocess.run(["virbot", "say", "robot go to the kitchen"], cwd=elsewhere, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    assert "0.00 language (PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))" in lines
    assert any(line.endswith("robot (move robot door-kitchen-dining kitchen)") for line in lines), run.stdout
    assert any(line.endswith("planner goal done: arrived") for line in lines), run.stdout
    assert any(line.endswith("world (LOC (OBJECT robot) (AT kitchen))") for line in lines), run.stdout
    assert not list(elsewhere.iterdir()), "virbot say wrote into the folder it ran in"

    check = subprocess.run(["virbot", "check"], cwd=elsewhere, env=env, capture_output=True, text=True, timeout=300)
    assert check.returncode == 0 and "no problems" in check.stdout, check.stdout + check.stderr
