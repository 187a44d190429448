#!/usr/bin/env bash
# gpu-check.sh: `quasar check-devices` on every OpenCL device, then a short
# GPU-vs-PoCL timing (path tracer and standard method with bdd 1, samples/s on
# cornell_box), in under 5 minutes, on a machine that may have no package
# registry: it uses the built binary and whatever was carried next to it
# (docs/devices.md, "Running on a GPU machine").
#
#   scripts/gpu-check.sh [BIN]      BIN: the quasar binary (default build/quasar)
#
# Carried libraries: BIN's folder may hold lib/ (libOpenCL.so.1 and the other
# libraries quasar links that a bare machine lacks) and pocl/ (PoCL's
# libpocl.so.2 and its pocl.icd); both are put on LD_LIBRARY_PATH and the
# PoCL icd is registered, so PoCL is the reference device there too.
# NVIDIA: if no nvidia.icd is registered in /etc/OpenCL/vendors, the script
# finds libnvidia-opencl.so.1 (driver folders, ldconfig -p), writes an
# nvidia.icd into a temp folder and points OCL_ICD_VENDORS at it.
# Exit status: that of check-devices (1 if any check failed); 3 if no binary.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${1:-$here/build/quasar}"
[[ -x "$BIN" ]] || { echo "gpu-check: no quasar binary at $BIN (build it, or carry build/quasar)"; exit 3; }
bindir="$(cd "$(dirname "$BIN")" && pwd)"
cd "$here"

# ---- libraries carried next to the binary --------------------------------
for d in "$bindir/lib" "$bindir/pocl"; do
  [[ -d "$d" ]] && export LD_LIBRARY_PATH="$d${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
done

vendors="$(mktemp -d /tmp/quasar-icd.XXXXXX)"
trap 'rm -rf "$vendors"' EXIT
own_icds=0
# Keep the system's registered vendors, then add ours: OCL_ICD_VENDORS replaces
# the default folder, so everything the loader should see goes in one folder.
if [[ -d /etc/OpenCL/vendors ]]; then
  for f in /etc/OpenCL/vendors/*.icd; do [[ -e "$f" ]] && cp "$f" "$vendors/"; done
fi
if [[ -f "$bindir/pocl/libpocl.so.2" ]]; then
  echo "$bindir/pocl/libpocl.so.2" > "$vendors/pocl-carried.icd"
  own_icds=1
fi

# ---- the NVIDIA driver's OpenCL library ------------------------------------
nvidia_registered=0
for f in /etc/OpenCL/vendors/*.icd; do
  [[ -e "$f" ]] && grep -q nvidia "$f" && nvidia_registered=1
done
nvlib=""
if [[ $nvidia_registered == 0 ]]; then
  for d in /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib /usr/local/nvidia/lib64 /usr/local/nvidia/lib \
           /usr/lib/x86_64-linux-gnu/nvidia/current /usr/lib/nvidia /usr/local/cuda/compat /run/nvidia/driver/usr/lib64; do
    if [[ -e "$d/libnvidia-opencl.so.1" ]]; then nvlib="$d/libnvidia-opencl.so.1"; break; fi
  done
  if [[ -z "$nvlib" ]] && command -v ldconfig >/dev/null; then
    nvlib="$(ldconfig -p 2>/dev/null | awk '/libnvidia-opencl\.so\.1/ {print $NF; exit}')"
  fi
  if [[ -n "$nvlib" ]]; then
    echo "$nvlib" > "$vendors/nvidia.icd"
    own_icds=1
    echo "gpu-check: registered $nvlib in $vendors/nvidia.icd (no system nvidia.icd)"
  fi
fi
[[ $own_icds == 1 ]] && export OCL_ICD_VENDORS="$vendors"

have_gpu=0
if [[ $nvidia_registered == 1 || -n "$nvlib" ]]; then have_gpu=1; fi
command -v nvidia-smi >/dev/null && nvidia-smi -L 2>/dev/null | sed 's/^/gpu-check: /'
"$BIN" devices || { echo "gpu-check: no OpenCL device at all"; exit 1; }
gpu_index="$("$BIN" devices | awk '/^  \[[0-9]+\]/ {i=$1; gsub(/[\[\]]/, "", i)} /type GPU/ {print i; exit}')"
pocl_index="$("$BIN" devices | awk '/^platform:/ {p = ($0 ~ /Portable Computing Language/)} /^  \[[0-9]+\]/ && p {i=$1; gsub(/[\[\]]/, "", i); print i; exit}')"
if [[ -z "$gpu_index" ]]; then
  if [[ $have_gpu == 1 ]]; then
    echo "gpu-check: NVIDIA's OpenCL library is present ($nvlib) but lists no GPU device"
  else
    echo "gpu-check: NO GPU FOUND (no nvidia.icd, no libnvidia-opencl.so.1): checking the other devices only"
  fi
fi

# ---- the checks --------------------------------------------------------------
echo
timeout 200 "$BIN" check-devices --spp 64
rc=$?
[[ $rc == 124 ]] && echo "gpu-check: check-devices ran past 200 s"

# ---- timing: samples/s, GPU vs PoCL, same scene, same run ----------------------
samples_per_s() {  # device method extra-args...: the median samples/s of the passes after the first
  local dev="$1" method="$2"; shift 2
  timeout 40 "$BIN" render scenes/cornell_box.json --method "$method" "$@" --device "$dev" --width 256 --height 256 \
    --time 8 --log json --quiet --out "$vendors/t.exr" 2>/dev/null |
    awk -F'"samples_per_s":' '/"type":"pass"/ && ++n > 1 {split($2, a, ","); print a[1]}' | sort -g |
    awk '{v[NR]=$1} END {if (NR) print v[int((NR+1)/2)]; else print "n/a"}'
}
echo
printf "%-26s %-14s %16s\n" "method" "device" "samples/s"
for m in "pt" "standard --bdd 1"; do
  for dev in ${gpu_index:+gpu:$gpu_index} ${pocl_index:+pocl:$pocl_index}; do
    # shellcheck disable=SC2086
    printf "%-26s %-14s %16s\n" "$m" "${dev%%:*}" "$(samples_per_s "${dev#*:}" $m)"
  done
done
[[ -z "$gpu_index" ]] && echo "gpu-check: no GPU found: timing on PoCL only"

# ---- the photon pipeline on the GPU: 2 x 10^6 photons a pass, 6 passes, off then on ------------
# (--photon-pipeline: the next pass's photons traced while the host builds the kd-tree; auto is on
# for GPUs, unmeasured until this runs; docs/performance.md "The photon pipeline")
if [[ -n "$gpu_index" ]]; then
  echo
  for p in off on; do
    t0=$(date +%s.%N)
    timeout 60 "$BIN" render scenes/cornell_box.json --method standard --photons 2000000 --spp 6 --width 256 \
      --height 256 --seed 7 --device "$gpu_index" --photon-pipeline $p --stats --quiet --out "$vendors/p$p.exr" 2>&1 |
      grep "photon passes 2-" | sed "s/^stats: /pipeline $p: /"
    echo "pipeline $p: wall $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.2f s", b - a}')"
  done
fi
exit $rc
