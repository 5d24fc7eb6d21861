#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The build is for baseline x86-64 (issue 18): only the ISA kernels may use wider vectors.
# Disassembles each given binary (a folder: every shared library under it) and fails if a
# function outside the kernels touches a 256-bit (%ymm) or 512-bit (%zmm) register or uses
# an AVX (VEX- or EVEX-encoded) instruction at all: %ymm and AVX only in a function whose
# name says avx2 or avx512 or that Eigen instantiated for 8-float vectors (cem_blocks_avx.cc),
# %zmm only in one that says avx512 or works on 16-float vectors. This catches a
# `#pragma GCC target` leaking into the sources after it (a unity build batches files into
# one translation unit), and an inline function of a header compiled for AVX2 in an ISA file
# being the copy the linker kept for the whole library.
#   baseline_code.sh BINARY|FOLDER...
set -euo pipefail
status=0 binaries=()
for arg in "$@"; do
  if [[ -d $arg ]]; then
    mapfile -t -O "${#binaries[@]}" binaries < <(find "$arg" -name '*.so*' -type f | sort)
  else
    binaries+=("$arg")
  fi
done
((${#binaries[@]} > 0)) || { echo "FAIL: no binaries to check"; exit 1; }
for binary in "${binaries[@]}"; do
  [[ -f $binary ]] || { echo "FAIL: no such binary: $binary"; exit 1; }
  bad=$(objdump -d --no-show-raw-insn -C "$binary" | awk '
    /^[0-9a-f]+ <.*>:$/ { fn = substr($0, index($0, "<")); next }
    /%zmm/ && fn !~ /avx512|__vector\(16\)/ { print "zmm " fn; next }
    /%ymm/ && fn !~ /avx2|avx512|__vector\((8|16)\)/ { print "ymm " fn; next }
    $2 ~ /^v/ && fn !~ /avx2|avx512|__vector\((8|16)\)/ { print "avx " fn }' | sort -u)
  wide=$(objdump -d --no-show-raw-insn "$binary" | grep -c '%[yz]mm' || true)
  if [[ -n $bad ]]; then
    echo "FAIL: $binary: functions outside the ISA kernels use wide vector registers or AVX instructions:"
    head -n 20 <<<"$bad"
    status=1
  else
    echo "ok: $binary ($wide instructions on wide registers, all in the ISA kernels)"
  fi
done
exit "$status"
