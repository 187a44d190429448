#!/usr/bin/env bash
# Renders the Mitsuba 3 references of tests/data/mitsuba/*.xml (scripts/mitsuba_refs.py), once, by
# hand: the references are committed and CI never runs Mitsuba. Installs Mitsuba 3.9.1 into a
# venv outside the repository when it is missing ($MITSUBA_VENV, default ../venv-mi next to the
# checkout) and uses the llvm_ad_rgb variant with Debian's libllvm19 (Debian's LLVM 14-16 fail
# with "Cannot select fminimum"); without libllvm19 it falls back to the slow scalar_rgb.
#
#   scripts/mitsuba-refs.sh                       # every scene, default sample count
#   scripts/mitsuba-refs.sh --spp 8192 tests/data/mitsuba/twin.xml
#   scripts/mitsuba-refs.sh --conductor-table     # the named conductors' RGB eta/k (import_mitsuba.cpp)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
VENV="${MITSUBA_VENV:-$ROOT/../venv-mi}"
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import mitsuba, numpy" 2>/dev/null; then
  echo "mitsuba-refs: installing Mitsuba into $VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q "mitsuba==3.9.1" numpy
fi
VARIANT=llvm_ad_rgb
LLVM="$(dpkg -L libllvm19 2>/dev/null | grep 'libLLVM\.so\.19\.1$' | head -n 1 || true)"
if [ -n "$LLVM" ]; then
  export DRJIT_LIBLLVM_PATH="$LLVM"
else
  echo "mitsuba-refs: libllvm19 not installed (apt-get install libllvm19): using scalar_rgb (slow)" >&2
  VARIANT=scalar_rgb
fi
args=() scenes=() table=0
while [ $# -gt 0 ]; do
  case "$1" in
    --conductor-table) args+=("$1"); table=1; shift ;;
    --*) args+=("$1" "$2"); shift 2 ;;
    *) scenes+=("$1"); shift ;;
  esac
done
if [ ${#scenes[@]} -eq 0 ] && [ $table -eq 0 ]; then scenes=("$ROOT"/tests/data/mitsuba/*.xml); fi
exec nice -n 19 "$VENV/bin/python" "$ROOT/scripts/mitsuba_refs.py" --variant "$VARIANT" ${args[@]+"${args[@]}"} ${scenes[@]+"${scenes[@]}"}
