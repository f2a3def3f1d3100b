#!/usr/bin/env bash
# Installs everything mamba-dqn's build, tests and tools need on Debian 12. Idempotent:
# packages already present are skipped by apt, and the venv is only created once.
# Usage: scripts/setup-deps.sh [--no-python]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

debian_packages=(
  build-essential cmake ninja-build pkg-config git
  libtorch-dev libopenblas0-openmp
  libbox2d-dev libyaml-cpp-dev libspdlog-dev libfmt-dev catch2 libboost-math-dev libcli11-dev
  libopencv-dev
  libprotobuf-dev protobuf-compiler  # TensorBoard event files (core/tensorboard/event.proto, compiled by protoc)
  python3-venv python3-dev
  pybind11-dev   # embedded-Python ALE backend of envs/atari (ale-py from the venv)
  zlib1g-dev curl  # scripts/build-ale.sh: ALE's C++ library from ale-py's source release
  python3-torch  # scripts/check_export.py: exported policies load with stock torch.jit.load (1.13, as libtorch-dev)
  clang libclang-rt-14-dev  # scripts/reliability: ASan/UBSan build and libFuzzer (libclang_rt.fuzzer)
)

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi

missing=()
for p in "${debian_packages[@]}"; do
  # No `| grep -q` under pipefail: an early grep exit can fail the pipeline by SIGPIPE.
  [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup-deps: all Debian packages present"
fi

# ALE's C++ library (.deps/ale), which the Atari envs use ahead of the embedded-Python backend.
bash "$root/scripts/build-ale.sh"

if [[ "${1:-}" == "--no-python" ]]; then exit 0; fi

# The Python venv holds the tooling of scripts/ (plots, parity tests against upstream envs).
venv="$root/.venv"
if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup-deps: creating $venv"
  /usr/bin/python3 -m venv "$venv"
fi
stamp="$venv/.mdqn-requirements"
if ! cmp -s "$root/scripts/requirements.txt" "$stamp" 2>/dev/null; then
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$root/scripts/requirements.txt"
  cp "$root/scripts/requirements.txt" "$stamp"
else
  echo "setup-deps: Python venv up to date"
fi
