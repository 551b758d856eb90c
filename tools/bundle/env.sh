# Source from bash to run the bundle's programs on a machine with nothing of ours installed:
#   source vggt-edge-*/env.sh && vggt-edge info
# Sets VK_LAYER_PATH (the bundled Khronos validation layer, for VGGT_EDGE_VALIDATE=1; unpacked on
# first use, see vge_validation_layer), puts bin/ on
# PATH, adds the bundled GCC runtime to LD_LIBRARY_PATH where the machine's is too old, and, unless VK_ICD_FILENAMES / VK_DRIVER_FILES is already set, chooses the machine's Vulkan
# driver: the bundled loader (lib/libvulkan.so.1) searches the standard folders itself, but a
# machine with only the NVIDIA driver may have its manifest elsewhere or none at all. The search:
#   1. VGGT_EDGE_ICD=FILE.json, if set;
#   2. NVIDIA manifests (nvidia_icd.json, nvidia_icd.x86_64.json) in the loader's folders
#      (/etc/vulkan/icd.d, /usr/share/vulkan/icd.d, /usr/local/..., $XDG_*_DIRS), under
#      /usr/lib/x86_64-linux-gnu/nvidia*, /usr/lib64/nvidia*, /usr/local/nvidia and next to the
#      driver's libnvidia-*.so libraries, if the library they name exists;
#   3. none, but libGLX_nvidia.so.0 exists (the driver's Vulkan ICD): a manifest pointing at it is
#      written into VGE_ICD_DIR (default: a temporary folder);
#   4. otherwise every other manifest of the loader's folders (lavapipe, Mesa's GPU drivers).
# VGE_ICD_NOTE says which was chosen and why; vge_find_icd returns 1 when there is no driver.
# A driver library outside the dynamic loader's default folders has its folder added to
# LD_LIBRARY_PATH (its own dependencies, libnvidia-glcore.so.*, live there too).

VGE_BUNDLE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export VGE_BUNDLE
export PATH="$VGE_BUNDLE/bin:$PATH"

# The validation layer travels gzipped (lib/libVkLayer_khronos_validation.so.gz, a third of its
# size) and is unpacked once per machine into VGE_LAYER_DIR (default: a folder named after the
# archive's checksum under ${XDG_CACHE_HOME:-$HOME/.cache}/vggt-edge/, or a temporary folder where
# that is not writable), with its manifest; VK_LAYER_PATH points there. Written through temporary
# names and renamed, so a run beside another, or one interrupted, never sees half a library.
vge_validation_layer() {
  local gz="$VGE_BUNDLE/lib/libVkLayer_khronos_validation.so.gz"
  local manifest="$VGE_BUNDLE/share/vulkan/VkLayer_khronos_validation.json.in" dir lib
  VGE_LAYER_NOTE="no validation layer in the bundle"
  [[ -f "$gz" && -f "$manifest" ]] || return 0
  dir="${VGE_LAYER_DIR:-${XDG_CACHE_HOME:-${HOME:-/nonexistent}/.cache}/vggt-edge/validation-layer-$(cksum <"$gz" | cut -d' ' -f1)}"
  if [[ ! -f "$dir/VkLayer_khronos_validation.json" ]]; then
    if ! mkdir -p "$dir" 2>/dev/null || [[ ! -w "$dir" ]]; then
      dir="$(mktemp -d "${TMPDIR:-/tmp}/vggt-edge-layer.XXXXXX")" || { VGE_LAYER_NOTE="nowhere to unpack it"; return 0; }
    fi
    lib="$dir/libVkLayer_khronos_validation.so"
    if ! { gzip -dc "$gz" >"$lib.tmp.$$" && mv -f "$lib.tmp.$$" "$lib" &&
           sed "s|@LIBRARY_PATH@|$lib|" "$manifest" >"$dir/manifest.tmp.$$" &&
           mv -f "$dir/manifest.tmp.$$" "$dir/VkLayer_khronos_validation.json"; }; then
      rm -f "$lib.tmp.$$" "$dir/manifest.tmp.$$"
      VGE_LAYER_NOTE="could not unpack $gz into $dir"
      return 0
    fi
  fi
  export VK_LAYER_PATH="$dir${VK_LAYER_PATH:+:$VK_LAYER_PATH}"
  VGE_LAYER_NOTE="the bundle's, unpacked in $dir"
}
vge_validation_layer

vge_default_lib_dirs=(/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu /lib64 /usr/lib64 /lib /usr/lib)

# The GCC runtime (lib/gcc-runtime/: libstdc++, libgcc_s) only where the machine's lacks the symbol
# versions the programs use (lib/gcc-runtime/needs-*): a newer one of the machine's stays in use.
vge_gcc_runtime() {
  local lib need d found
  VGE_GCC_RUNTIME_NOTE="the machine's libstdc++ and libgcc_s"
  for lib in libstdc++.so.6 libgcc_s.so.1; do
    need="$(cat "$VGE_BUNDLE/lib/gcc-runtime/needs-${lib%%.so*}" 2>/dev/null)"
    found=""
    for d in "${vge_default_lib_dirs[@]}"; do
      if [[ -e "$d/$lib" ]]; then found="$d/$lib"; break; fi
    done
    if [[ -z "$found" ]] || { [[ -n "$need" ]] && ! grep -aq "$need" "$found"; }; then
      export LD_LIBRARY_PATH="$VGE_BUNDLE/lib/gcc-runtime${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
      VGE_GCC_RUNTIME_NOTE="the bundle's libstdc++ and libgcc_s (the machine's ${found:-$lib is missing}${found:+ lacks $need})"
      return 0
    fi
  done
}
vge_gcc_runtime

# The folders the loader reads manifests from, in its order (Vulkan-Loader docs, Linux).
vge_icd_dirs() {
  local d
  local IFS=:
  for d in ${XDG_CONFIG_HOME:-${HOME:-/nonexistent}/.config} ${XDG_CONFIG_DIRS:-/etc/xdg} /etc ${XDG_DATA_HOME:-${HOME:-/nonexistent}/.local/share} \
           ${XDG_DATA_DIRS:-/usr/local/share:/usr/share} /usr/local/etc /usr/share /usr/local/share; do
    if [[ -d "$d/vulkan/icd.d" ]]; then echo "$d/vulkan/icd.d"; fi
  done | awk '!seen[$0]++'
}

# The files in the folders given one a line on stdin that match one of the globs given.
vge_files_in() {
  local d f p
  while read -r d; do
    for p in "$@"; do
      for f in "$d"/$p; do
        if [[ -f "$f" ]]; then echo "$f"; fi
      done
    done
  done
}

# Folders that may hold the NVIDIA driver's libraries (distribution packages, the .run installer,
# containers: the NVIDIA container toolkit mounts them into the system folder or /usr/local/nvidia).
vge_nvidia_lib_dirs() {
  local d f
  local IFS=:
  {
    for d in ${LD_LIBRARY_PATH:-} "${vge_default_lib_dirs[@]}" /usr/local/nvidia/lib64 /usr/local/nvidia/lib \
             /usr/lib/x86_64-linux-gnu/nvidia* /usr/lib/x86_64-linux-gnu/nvidia*/* /usr/lib64/nvidia* /usr/lib/nvidia*; do
      [[ -d "$d" ]] || continue
      for f in "$d"/libnvidia-*.so* "$d"/libGLX_nvidia.so.0; do
        if [[ -e "$f" ]]; then echo "$d"; break; fi
      done
    done
    # The dynamic loader's cache (ldconfig -p) knows folders listed in /etc/ld.so.conf.d.
    { ldconfig -p || /sbin/ldconfig -p; } 2>/dev/null | awk '/libnvidia-|libGLX_nvidia/ { sub("/[^/]*$", "", $NF); print $NF }'
  } | awk '!seen[$0]++'
}

# The path of a manifest's library_path: absolute, relative to the manifest, or a bare name the
# dynamic loader would find (LD_LIBRARY_PATH, its cache, the default folders, the NVIDIA folders).
vge_icd_library() {
  local json="$1" lib d
  lib="$(sed -n 's/.*"library_path"[[:space:]]*:[[:space:]]*"\([^"]*\)".*/\1/p' "$json" | head -n 1)"
  [[ -n "$lib" ]] || return 1
  if [[ "$lib" == /* ]]; then
    if [[ -e "$lib" ]]; then echo "$lib"; return 0; fi
    return 1
  fi
  if [[ "$lib" == */* ]]; then
    if [[ -e "$(dirname "$json")/$lib" ]]; then echo "$(dirname "$json")/$lib"; return 0; fi
    return 1
  fi
  while read -r d; do
    if [[ -e "$d/$lib" ]]; then echo "$d/$lib"; return 0; fi
  done < <(vge_nvidia_lib_dirs; printf '%s\n' "${vge_default_lib_dirs[@]}")
  return 1
}

vge_use_driver_dir() {
  local dir="$1" d
  for d in "${vge_default_lib_dirs[@]}" ${LD_LIBRARY_PATH//:/ }; do
    if [[ "$dir" == "$d" ]]; then return 0; fi
  done
  export LD_LIBRARY_PATH="$dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

vge_find_icd() {
  VGE_ICD_NOTE=""
  if [[ -n "${VGGT_EDGE_ICD:-}" ]]; then
    [[ -f "$VGGT_EDGE_ICD" ]] || { VGE_ICD_NOTE="VGGT_EDGE_ICD=$VGGT_EDGE_ICD: no such file"; return 1; }
    export VK_ICD_FILENAMES="$VGGT_EDGE_ICD" VK_DRIVER_FILES="$VGGT_EDGE_ICD"
    VGE_ICD_NOTE="$VGGT_EDGE_ICD (VGGT_EDGE_ICD)"
    return 0
  fi
  if [[ -n "${VK_ICD_FILENAMES:-}${VK_DRIVER_FILES:-}" ]]; then
    VGE_ICD_NOTE="${VK_DRIVER_FILES:-$VK_ICD_FILENAMES} (from the environment)"
    return 0
  fi
  local json lib d skipped="" others=()
  local -a nvidia=()
  while read -r json; do
    nvidia+=("$json")
  done < <({ vge_icd_dirs; vge_nvidia_lib_dirs; } | awk '!seen[$0]++' | vge_files_in nvidia_icd.json nvidia_icd.x86_64.json)
  for json in "${nvidia[@]}"; do
    if lib="$(vge_icd_library "$json")"; then
      vge_use_driver_dir "$(dirname "$lib")"
      export VK_ICD_FILENAMES="$json" VK_DRIVER_FILES="$json"
      VGE_ICD_NOTE="$json (NVIDIA manifest; driver $lib)"
      return 0
    fi
    skipped+=" $json (its library is not on this machine)"
  done
  while read -r d; do
    if [[ -e "$d/libGLX_nvidia.so.0" ]]; then
      local icd_dir="${VGE_ICD_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/vge-icd.XXXXXX")}"
      mkdir -p "$icd_dir"
      printf '{\n  "file_format_version": "1.0.0",\n  "ICD": { "library_path": "%s", "api_version": "1.3.0" }\n}\n' \
        "$d/libGLX_nvidia.so.0" >"$icd_dir/nvidia_icd.json"
      vge_use_driver_dir "$d"
      export VK_ICD_FILENAMES="$icd_dir/nvidia_icd.json" VK_DRIVER_FILES="$icd_dir/nvidia_icd.json"
      VGE_ICD_NOTE="$icd_dir/nvidia_icd.json (written here: no NVIDIA manifest found${skipped:+, skipped:$skipped}; driver $d/libGLX_nvidia.so.0)"
      return 0
    fi
  done < <(vge_nvidia_lib_dirs)
  while read -r json; do
    [[ "$(basename "$json")" == nvidia_icd* ]] && continue
    if vge_icd_library "$json" >/dev/null; then others+=("$json"); fi
  done < <(vge_icd_dirs | vge_files_in '*.json')
  if ((${#others[@]} > 0)); then
    local joined
    joined="$(IFS=:; echo "${others[*]}")"
    export VK_ICD_FILENAMES="$joined" VK_DRIVER_FILES="$joined"
    VGE_ICD_NOTE="$joined (no NVIDIA driver${skipped:+; skipped:$skipped})"
    return 0
  fi
  VGE_ICD_NOTE="no Vulkan driver found: no ICD manifest in $(vge_icd_dirs | tr '\n' ' ')and no libGLX_nvidia.so.0${skipped:+; skipped:$skipped}. In a container the NVIDIA driver's Vulkan part is mounted only with NVIDIA_DRIVER_CAPABILITIES including graphics (or all)"
  return 1
}
