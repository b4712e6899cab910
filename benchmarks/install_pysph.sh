#!/usr/bin/env bash
# Install PySPH 1.0b2 from PyPI into its own virtual environment (builds from source, ~3 min).
# Usage: bash benchmarks/install_pysph.sh [VENV]   (default: .venv-pysph)
set -euo pipefail
venv="${1:-.venv-pysph}"
python3 -m venv "$venv"
"$venv/bin/pip" install -q -U pip setuptools wheel
"$venv/bin/pip" install -q pysph
"$venv/bin/python" -c "import pysph; print('pysph', pysph.__version__)"
