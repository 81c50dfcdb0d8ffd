# Sourced by the campaign scripts (replicate.sh, inheritance.sh) after they set HERE and DB:
# the project's lamarckctl and python (the virtual environment's, else the ones on PATH;
# LAMARCKCTL and PYTHON override both), and L, lamarckctl on the campaign's store.
LAMARCKCTL="${LAMARCKCTL:-$HERE/../../.venv/bin/lamarckctl}"
if [ ! -x "$LAMARCKCTL" ]; then
    LAMARCKCTL="lamarckctl"
fi
PYTHON="${PYTHON:-$HERE/../../.venv/bin/python}"
if [ ! -x "$PYTHON" ]; then
    PYTHON="python3"
fi
L() { "$LAMARCKCTL" --db "$DB" "$@"; }
