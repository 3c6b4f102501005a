"""The package itself: version, stubs, docstrings, the example script."""

import os
import subprocess
import sys
from pathlib import Path

import cohex

SOURCE = Path(__file__).resolve().parents[2]


def test_version():
    assert cohex.__version__.count(".") == 2


def test_every_public_function_has_a_docstring():
    public = [cohex.data.read, cohex.data.kind, cohex.data.split, cohex.data.write_pairs,
              cohex.data.write_triplets, cohex.data.to_pandas, cohex.datagen.generate,
              cohex.datagen.stream, cohex.datagen.space, cohex.rules.label, cohex.eval.report,
              cohex.eval.tables_markdown, cohex.Model, cohex.Model.predict,
              cohex.Model.tokenize, cohex.explain, cohex.set_quiet]
    for f in public:
        assert f.__doc__ and len(f.__doc__) > 40, f


def test_stubs_name_the_package_api():
    stub = (Path(cohex.__file__).parent / "__init__.pyi").read_text()
    for name in ("class Model", "def predict", "def tokenize", "def explain", "class UserError",
                 "__version__", "class Predictions"):
        assert name in stub
    assert (Path(cohex.__file__).parent / "py.typed").exists()


def test_user_error_is_a_value_error():
    assert issubclass(cohex.UserError, ValueError)


def test_example_script_runs(tmp_path):
    script = SOURCE / "examples" / "python" / "reproduce_table_iv.py"
    r = subprocess.run([sys.executable, str(script), "--out", str(tmp_path)],
                       capture_output=True, text=True, cwd=SOURCE, env=os.environ.copy())
    assert r.returncode == 0, r.stderr
    assert "Table IV" in r.stdout
    assert (tmp_path / "report.json").exists()


def test_cmake_install_gives_an_importable_package(tmp_path):
    build = Path(os.environ.get("COHEX_BINARY", SOURCE / "build" / "cohex")).parent
    r = subprocess.run(["cmake", "--install", str(build), "--prefix", str(tmp_path),
                        "--component", "python"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    site = tmp_path / "lib" / "python3" / "dist-packages"
    assert (site / "cohex" / "__init__.pyi").exists()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    r = subprocess.run([sys.executable, "-c", "import cohex; print(cohex.__file__, "
                        "cohex.__version__)"], capture_output=True, text=True, env=env,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(str(site)) and r.stdout.split()[1] == cohex.__version__


def test_the_deb_python3_cohex_holds_an_importable_package(tmp_path):
    build = Path(os.environ.get("COHEX_BINARY", SOURCE / "build" / "cohex")).parent
    r = subprocess.run(["cpack", "-G", "DEB", "-B", str(tmp_path / "out")], cwd=build,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    deb = tmp_path / "out" / f"python3-cohex_{cohex.__version__}_amd64.deb"
    control = subprocess.run(["dpkg-deb", "-f", str(deb), "Package", "Depends"],
                             capture_output=True, text=True, check=True).stdout
    assert "Package: python3-cohex" in control and f"cohex (= {cohex.__version__})" in control
    assert (tmp_path / "out" / f"cohex_{cohex.__version__}_amd64.deb").exists()
    subprocess.run(["dpkg-deb", "-x", str(deb), str(tmp_path / "root")], check=True)
    site = tmp_path / "root" / "usr" / "lib" / "python3" / "dist-packages"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    r = subprocess.run([sys.executable, "-c", "import cohex; print(cohex.__file__)"],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(str(site))


def test_the_docs_import_command_runs_as_written():
    # README.md and docs/python.md show it; run from the checkout's root, with this build's
    # folder in place of build/ when it is another.
    command = 'PYTHONPATH=build/python /usr/bin/python3 -c "import cohex; print(cohex.__version__)"'
    for page in ("README.md", "docs/python.md"):
        assert command in (SOURCE / page).read_text(), page
    build = Path(os.environ.get("COHEX_BINARY", SOURCE / "build" / "cohex")).parent
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(command.replace("build/python", str(build / "python")), shell=True,
                       cwd=SOURCE, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == cohex.__version__
