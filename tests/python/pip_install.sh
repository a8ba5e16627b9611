#!/bin/sh
# `pip install .` from the repository into a new virtual environment, then lightwell used from
# there, away from the source tree: the module imports, solves the Cornell Box as the
# executable installed beside it does, and that executable runs.
#   pip_install.sh PYTHON REPOSITORY VENV
set -eu
python=$1 root=$2 venv=$3
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$root"
cd "$venv"
"$venv/bin/python" -c "import lightwell; print('lightwell', lightwell.__version__, 'from', lightwell.__file__)"
"$venv/bin/python" - "$root" <<'PY'
import json, os, subprocess, sys, tempfile
import lightwell
root = sys.argv[1]
assert lightwell.__file__.startswith(sys.prefix), lightwell.__file__  # the installed package
scene = os.path.join(root, "data", "cornell-box", "scene.json")
exe = lightwell.executable()
assert exe.startswith(sys.prefix), exe
with tempfile.TemporaryDirectory() as out:
    subprocess.run([exe, "--quiet", "solve", scene, "-o", out], check=True, stdout=subprocess.DEVNULL)
    report = json.load(open(os.path.join(out, "report.json")))
sol = lightwell.solve(scene)
assert report == json.loads(sol.report_json()), "the installed package and executable agree"
print("solved", sol, "Eavg", sol.grids["floor"].Eavg_lx, "lx")
PY
"$venv/bin/lightwell" --version
